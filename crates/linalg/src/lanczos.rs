//! The lowest eigenpairs of large sparse K φ = λ M φ by shift-invert Lanczos.
