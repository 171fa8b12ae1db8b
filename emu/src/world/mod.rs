//! The 2-D world: arenas, obstacles, kinematics, sonar and IR physics (being written).
