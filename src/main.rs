fn main() {
    std::process::exit(skyfleet::cli::main());
}
