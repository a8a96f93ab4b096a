//! What can go wrong on the GPU, each case naming what is missing.

/// An error of the GPU backend. None of them is a panic: wgpu's validation errors are caught
/// by error scopes and its device-lost reports by a callback, and both come back as values.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter matched (none at all, none of the hardware kind `auto` takes, or none whose
    /// name contains `PENUMBRA_ADAPTER`).
    #[error("no GPU adapter: {0}")]
    NoAdapter(String),
    /// The adapter refused a device.
    #[error("the adapter {adapter} gave no device: {reason}")]
    NoDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        reason: String,
    },
    /// The scene uses something the GPU backend does not have.
    #[error("the GPU backend does not support {0} (render it on the CPU: --device cpu, or device=\"cpu\" in Python)")]
    Unsupported(String),
    /// The scene needs more than the adapter allows.
    #[error("{what} needs {needed} bytes, more than the adapter's limit {limit_name} = {limit}")]
    TooLarge {
        /// Which buffer.
        what: &'static str,
        /// Bytes it needs.
        needed: u64,
        /// The wgpu limit it exceeds.
        limit_name: &'static str,
        /// The limit's value.
        limit: u64,
    },
    /// wgpu reported a validation or out-of-memory error (a bug of ours, or memory).
    #[error("the GPU reported an error during {during}: {message}")]
    Device {
        /// The step that failed.
        during: &'static str,
        /// wgpu's message.
        message: String,
    },
    /// The device was lost (driver reset, kernel fault, unplugged).
    #[error("the GPU device was lost: {0}")]
    Lost(String),
    /// A checkpoint could not be written.
    #[error(transparent)]
    Checkpoint(#[from] penumbra::Error),
    /// A submission did not finish within the time allowed.
    #[error("the GPU did not finish {during} within {seconds} s")]
    Timeout {
        /// The step that timed out.
        during: &'static str,
        /// The time allowed.
        seconds: u64,
    },
}

/// The backend's results.
pub type Result<T> = std::result::Result<T, GpuError>;
