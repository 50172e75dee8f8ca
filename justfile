# Task runner for the workspace. `just --list` shows the recipes.

default:
    @just --list

# The README's test command.
test:
    cargo test --workspace --release

# Lints as CI expects them.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets --release -- -D warnings
