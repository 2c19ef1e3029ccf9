//! The twophase command line: parse, call the library, print.

fn main() {
    println!("twophase {}", env!("CARGO_PKG_VERSION"));
}
