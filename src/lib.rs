//! The `ballast` command as a library: every subcommand is a function that tests call too.
