fn main() -> std::process::ExitCode {
    launchopt::cli::run()
}
