//! CPU self-check for `robo80 run` (being written).
