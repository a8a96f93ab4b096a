//! The part of Open Image Denoise 2's C API (`oidn.h`) penumbra calls, declared here from the
//! documented signatures: opaque handles, a few enum values, and a table of function pointers
//! resolved by name from the loaded library.

use std::ffi::{c_char, c_void};

/// `OIDNDevice`, `OIDNBuffer`, `OIDNFilter`: opaque, reference-counted handles.
pub type Handle = *mut c_void;

/// `OIDN_DEVICE_TYPE_DEFAULT`: the likely fastest device (a supported GPU, else the CPU).
pub const DEVICE_TYPE_DEFAULT: i32 = 0;
/// `OIDN_FORMAT_FLOAT3`: three 32-bit floats per pixel.
pub const FORMAT_FLOAT3: i32 = 3;
/// `OIDN_ERROR_NONE`.
pub const ERROR_NONE: i32 = 0;

/// `OIDN_QUALITY_*` values of the filters' `quality` parameter.
pub mod quality {
    /// `OIDN_QUALITY_DEFAULT` (high).
    pub const DEFAULT: i32 = 0;
    /// `OIDN_QUALITY_FAST`.
    pub const FAST: i32 = 4;
    /// `OIDN_QUALITY_BALANCED`.
    pub const BALANCED: i32 = 5;
    /// `OIDN_QUALITY_HIGH`.
    pub const HIGH: i32 = 6;
}

/// The `OIDNDeviceType` names of the device `type` values, for messages.
pub fn device_type_name(value: i32) -> &'static str {
    match value {
        1 => "CPU",
        2 => "SYCL",
        3 => "CUDA",
        4 => "HIP",
        5 => "Metal",
        _ => "unknown",
    }
}

/// The functions, resolved from one loaded library; plain function pointers, valid for as
/// long as the library stays loaded (for the process: see [`super::library`]).
#[allow(missing_docs)] // each field is the C function of the same name
pub struct Api {
    pub new_device: unsafe extern "C" fn(i32) -> Handle,
    pub commit_device: unsafe extern "C" fn(Handle),
    pub get_device_int: unsafe extern "C" fn(Handle, *const c_char) -> i32,
    pub get_device_error: unsafe extern "C" fn(Handle, *mut *const c_char) -> i32,
    pub release_device: unsafe extern "C" fn(Handle),
    pub new_buffer: unsafe extern "C" fn(Handle, usize) -> Handle,
    pub write_buffer: unsafe extern "C" fn(Handle, usize, usize, *const c_void),
    pub read_buffer: unsafe extern "C" fn(Handle, usize, usize, *mut c_void),
    pub release_buffer: unsafe extern "C" fn(Handle),
    pub new_filter: unsafe extern "C" fn(Handle, *const c_char) -> Handle,
    #[allow(clippy::type_complexity)]
    pub set_filter_image:
        unsafe extern "C" fn(Handle, *const c_char, Handle, i32, usize, usize, usize, usize, usize),
    pub set_filter_bool: unsafe extern "C" fn(Handle, *const c_char, bool),
    pub set_filter_int: unsafe extern "C" fn(Handle, *const c_char, i32),
    pub commit_filter: unsafe extern "C" fn(Handle),
    pub execute_filter: unsafe extern "C" fn(Handle),
    pub release_filter: unsafe extern "C" fn(Handle),
}

impl Api {
    /// Every function from `library`; an error naming the first symbol it lacks (an OIDN
    /// older than 2, or another library under the name).
    pub fn resolve(library: &'static libloading::Library) -> Result<Api, String> {
        /// One symbol as a plain function pointer of the field's type.
        fn get<T: Copy>(library: &'static libloading::Library, name: &str) -> Result<T, String> {
            let symbol = format!("{name}\0");
            // SAFETY: the field's type is the documented C signature of `name`.
            unsafe { library.get::<T>(symbol.as_bytes()) }
                .map(|s| *s)
                .map_err(|e| format!("not Open Image Denoise 2: no {name} ({e})"))
        }
        Ok(Api {
            new_device: get(library, "oidnNewDevice")?,
            commit_device: get(library, "oidnCommitDevice")?,
            get_device_int: get(library, "oidnGetDeviceInt")?,
            get_device_error: get(library, "oidnGetDeviceError")?,
            release_device: get(library, "oidnReleaseDevice")?,
            new_buffer: get(library, "oidnNewBuffer")?,
            write_buffer: get(library, "oidnWriteBuffer")?,
            read_buffer: get(library, "oidnReadBuffer")?,
            release_buffer: get(library, "oidnReleaseBuffer")?,
            new_filter: get(library, "oidnNewFilter")?,
            set_filter_image: get(library, "oidnSetFilterImage")?,
            set_filter_bool: get(library, "oidnSetFilterBool")?,
            set_filter_int: get(library, "oidnSetFilterInt")?,
            commit_filter: get(library, "oidnCommitFilter")?,
            execute_filter: get(library, "oidnExecuteFilter")?,
            release_filter: get(library, "oidnReleaseFilter")?,
        })
    }
}
