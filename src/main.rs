//! robo80: the command line.
fn main() {
    println!("robo80: skeleton");
}
