//! Owned OIDN objects over the raw [`Api`]: a device, its buffers and filters, each released
//! when dropped, every call followed by a look at the device's error so that OIDN's own
//! messages come back as penumbra errors.

use super::api::{self, Api, Handle};
use crate::error::{Error, Result};
use std::ffi::{c_char, CStr, CString};

/// A committed OIDN device.
pub struct Device {
    api: &'static Api,
    handle: Handle,
}

// SAFETY: OIDN's API calls are thread-safe (calls on one device are serialised by OIDN);
// the handle is only an address.
unsafe impl Send for Device {}

/// A C string for a parameter name (all of them are literals without NULs).
fn c_name(name: &str) -> CString {
    CString::new(name).expect("parameter names have no NUL")
}

impl Device {
    /// The default device (a supported GPU, else the CPU), committed.
    pub fn new(api: &'static Api) -> Result<Device> {
        // SAFETY: a documented call with a valid enum value.
        let handle = unsafe { (api.new_device)(api::DEVICE_TYPE_DEFAULT) };
        if handle.is_null() {
            return Err(Error::Denoise(format!(
                "no device: {}",
                last_error(api, std::ptr::null_mut()).unwrap_or_else(|| "no reason given".into())
            )));
        }
        let device = Device { api, handle };
        // SAFETY: a live device handle.
        unsafe { (api.commit_device)(handle) };
        device.check("creating the device")?;
        Ok(device)
    }

    /// The device's type (CPU, CUDA, ...), for messages.
    pub fn type_name(&self) -> &'static str {
        let name = c_name("type");
        // SAFETY: a live device and a NUL-terminated parameter name.
        api::device_type_name(unsafe { (self.api.get_device_int)(self.handle, name.as_ptr()) })
    }

    /// The device's pending error as a penumbra error saying what was being done, if any.
    pub fn check(&self, doing: &str) -> Result<()> {
        match last_error(self.api, self.handle) {
            None => Ok(()),
            Some(message) => Err(Error::Denoise(format!("{doing}: {message}"))),
        }
    }

    /// A buffer holding `data`.
    pub fn buffer_from(&self, data: &[f32]) -> Result<Buffer<'_>> {
        let bytes = std::mem::size_of_val(data);
        // SAFETY: a live device.
        let handle = unsafe { (self.api.new_buffer)(self.handle, bytes) };
        self.check("allocating a buffer")?;
        if handle.is_null() {
            return Err(Error::Denoise("allocating a buffer: no buffer".into()));
        }
        let buffer = Buffer {
            device: self,
            handle,
            len: data.len(),
        };
        // SAFETY: the buffer holds `bytes` bytes, `data` as many.
        unsafe { (self.api.write_buffer)(handle, 0, bytes, data.as_ptr().cast()) };
        self.check("filling a buffer")?;
        Ok(buffer)
    }

    /// A new filter of `kind` ("RT").
    pub fn filter(&self, kind: &str) -> Result<Filter<'_>> {
        let name = c_name(kind);
        // SAFETY: a live device and a NUL-terminated type name.
        let handle = unsafe { (self.api.new_filter)(self.handle, name.as_ptr()) };
        self.check("creating a filter")?;
        if handle.is_null() {
            return Err(Error::Denoise(format!("no {kind} filter")));
        }
        Ok(Filter {
            device: self,
            handle,
        })
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: the last reference penumbra holds; buffers and filters borrow the device,
        // so they are released first.
        unsafe { (self.api.release_device)(self.handle) };
    }
}

/// The device's (or, for a null device, the thread's) pending error, clearing it.
fn last_error(api: &Api, device: Handle) -> Option<String> {
    let mut message: *const c_char = std::ptr::null();
    // SAFETY: a live or null device handle and a place for the message pointer.
    let code = unsafe { (api.get_device_error)(device, &mut message) };
    if code == api::ERROR_NONE {
        return None;
    }
    let text = if message.is_null() {
        String::new()
    } else {
        // SAFETY: OIDN returns a NUL-terminated string valid until its next call.
        unsafe { CStr::from_ptr(message) }
            .to_string_lossy()
            .into_owned()
    };
    Some(format!("Open Image Denoise error {code}: {text}"))
}

/// A buffer of f32 values on a device.
pub struct Buffer<'d> {
    device: &'d Device,
    handle: Handle,
    len: usize,
}

impl Buffer<'_> {
    /// The buffer's values.
    pub fn read(&self) -> Result<Vec<f32>> {
        let mut out = vec![0f32; self.len];
        // SAFETY: `out` has room for the buffer's bytes.
        unsafe {
            (self.device.api.read_buffer)(
                self.handle,
                0,
                std::mem::size_of_val(out.as_slice()),
                out.as_mut_ptr().cast(),
            )
        };
        self.device.check("reading the result")?;
        Ok(out)
    }
}

impl Drop for Buffer<'_> {
    fn drop(&mut self) {
        // SAFETY: penumbra's reference; a filter using the buffer holds its own.
        unsafe { (self.device.api.release_buffer)(self.handle) };
    }
}

/// A filter on a device.
pub struct Filter<'d> {
    device: &'d Device,
    handle: Handle,
}

impl Filter<'_> {
    /// Sets the image parameter `name` to `buffer`, `width x height` FLOAT3 pixels packed.
    pub fn image(
        &self,
        name: &str,
        buffer: &Buffer<'_>,
        width: usize,
        height: usize,
    ) -> Result<()> {
        let c = c_name(name);
        // SAFETY: live filter and buffer, the buffer holding 3 floats per pixel (checked by
        // the caller); strides 0 mean packed.
        unsafe {
            (self.device.api.set_filter_image)(
                self.handle,
                c.as_ptr(),
                buffer.handle,
                api::FORMAT_FLOAT3,
                width,
                height,
                0,
                0,
                0,
            )
        };
        self.device.check(&format!("setting the {name} image"))
    }

    /// Sets the bool parameter `name`.
    pub fn set_bool(&self, name: &str, value: bool) -> Result<()> {
        let c = c_name(name);
        // SAFETY: a live filter and a NUL-terminated name.
        unsafe { (self.device.api.set_filter_bool)(self.handle, c.as_ptr(), value) };
        self.device.check(&format!("setting {name}"))
    }

    /// Sets the int parameter `name`.
    pub fn set_int(&self, name: &str, value: i32) -> Result<()> {
        let c = c_name(name);
        // SAFETY: a live filter and a NUL-terminated name.
        unsafe { (self.device.api.set_filter_int)(self.handle, c.as_ptr(), value) };
        self.device.check(&format!("setting {name}"))
    }

    /// Commits the parameters and runs the filter; `what` names it in errors.
    pub fn run(&self, what: &str) -> Result<()> {
        // SAFETY: a live filter whose images were set.
        unsafe { (self.device.api.commit_filter)(self.handle) };
        self.device.check(&format!("preparing the {what} filter"))?;
        // SAFETY: as above, committed.
        unsafe { (self.device.api.execute_filter)(self.handle) };
        self.device.check(&format!("running the {what} filter"))
    }
}

impl Drop for Filter<'_> {
    fn drop(&mut self) {
        // SAFETY: penumbra's reference to a live filter.
        unsafe { (self.device.api.release_filter)(self.handle) };
    }
}
