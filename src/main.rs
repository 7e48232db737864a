fn main() {
    println!("ambrotor");
}
