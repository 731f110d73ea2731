fn main() {
    std::process::exit(screenflow::cli::run(std::env::args_os()));
}
