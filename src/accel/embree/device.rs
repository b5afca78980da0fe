//! The Embree device: a reference-counted handle that owns its error callback.
//!
//! Embree reports errors through a per-device callback. The callback's user
//! pointer is a boxed [`ErrorSink`] owned by the device; the callback is detached
//! and the device released before the sink is freed, so Embree never sees a
//! dangling pointer. Errors are collected, not polled: builders call
//! [`Device::take_errors`] after each build step and turn what they find into a
//! `Result`. Queries never look at errors.

use super::ffi;
use std::ffi::{CStr, CString, c_char, c_void};
use std::fmt;
use std::sync::{Arc, Mutex};

/// The packet widths a device traces natively ([`Device::native_packets`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NativePackets {
    pub ray8: bool,
    pub ray16: bool,
}

/// Errors Embree reported through the device callback, in order.
#[derive(Default)]
struct ErrorSink {
    errors: Mutex<Vec<String>>,
}

impl ErrorSink {
    fn push(&self, message: String) {
        // A poisoned lock still holds valid strings; keep collecting.
        let mut errors = self.errors.lock().unwrap_or_else(|p| p.into_inner());
        errors.push(message);
    }

    fn take(&self) -> Vec<String> {
        let mut errors = self.errors.lock().unwrap_or_else(|p| p.into_inner());
        std::mem::take(&mut *errors)
    }
}

/// Human-readable name of an Embree error code.
pub(super) fn error_name(code: ffi::RTCError) -> String {
    match code {
        ffi::RTC_ERROR_NONE => "no error".into(),
        ffi::RTC_ERROR_UNKNOWN => "unknown error".into(),
        ffi::RTC_ERROR_INVALID_ARGUMENT => "invalid argument".into(),
        ffi::RTC_ERROR_INVALID_OPERATION => "invalid operation".into(),
        ffi::RTC_ERROR_OUT_OF_MEMORY => "out of memory".into(),
        ffi::RTC_ERROR_UNSUPPORTED_CPU => "unsupported CPU".into(),
        ffi::RTC_ERROR_CANCELLED => "cancelled".into(),
        other => format!("error code {other}"),
    }
}

/// The device's error callback. Never unwinds into C: the body runs inside
/// `catch_unwind`, and a panic there (only possible on allocation failure) is
/// dropped.
extern "C" fn on_error(user: *mut c_void, code: ffi::RTCError, message: *const c_char) {
    let _ = std::panic::catch_unwind(|| {
        let text = if message.is_null() {
            String::new()
        } else {
            // SAFETY: Embree passes a NUL-terminated string valid for the
            // duration of the callback; it is copied before returning.
            unsafe { CStr::from_ptr(message) }
                .to_string_lossy()
                .into_owned()
        };
        if user.is_null() {
            return;
        }
        // SAFETY: `user` is the `ErrorSink` boxed in `DeviceInner`, which is
        // freed only after the callback has been detached (see `Drop`), and the
        // sink is only used through `&self` (a Mutex), so a shared reference
        // from any Embree thread is sound.
        let sink = unsafe { &*(user as *const ErrorSink) };
        sink.push(format!("{}: {text}", error_name(code)));
    });
}

struct DeviceInner {
    raw: ffi::RTCDevice,
    /// Target of the callback's user pointer; outlives `raw`'s callback.
    sink: Box<ErrorSink>,
}

// SAFETY: Embree's device API is thread-safe (any thread may create objects on
// it or read its properties), and the only Rust state, the sink, is a Mutex.
unsafe impl Send for DeviceInner {}
// SAFETY: as above; `&DeviceInner` only exposes thread-safe operations.
unsafe impl Sync for DeviceInner {}

impl Drop for DeviceInner {
    fn drop(&mut self) {
        // SAFETY: `raw` is the valid device created in `Device::with_config`; we
        // hold one reference and give it up here. The callback is detached first
        // so that Embree cannot reach `sink` after it is freed, even if Embree
        // objects we do not know about still keep the device alive.
        unsafe {
            ffi::rtcSetDeviceErrorFunction(self.raw, None, std::ptr::null_mut());
            ffi::rtcReleaseDevice(self.raw);
        }
    }
}

/// A reference-counted Embree device. Cloning is cheap and shares the device;
/// every scene and geometry keeps a clone, so the device (and its error
/// callback) lives as long as anything built on it.
#[derive(Clone)]
pub struct Device {
    inner: Arc<DeviceInner>,
}

impl fmt::Debug for Device {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Device")
            .field("version", &self.version())
            .finish()
    }
}

impl Device {
    /// A device with Embree's default configuration.
    pub fn new() -> Result<Self, String> {
        Self::with_config("")
    }

    /// A device with an Embree configuration string such as `"threads=2,verbose=0"`.
    /// Errors when the string holds a NUL byte or Embree refuses it, and when
    /// the library writes hits past the room Ember gives them (a header that
    /// does not match the library; see `layout.rs`).
    pub fn with_config(config: &str) -> Result<Self, String> {
        let config = CString::new(config)
            .map_err(|_| "embree device config contains a NUL byte".to_string())?;
        // SAFETY: `config` is NUL-terminated and outlives the call; Embree
        // copies what it needs.
        let raw = unsafe { ffi::rtcNewDevice(config.as_ptr()) };
        if raw.is_null() {
            // SAFETY: a null device asks for the thread's last device-creation error.
            let code = unsafe { ffi::rtcGetDeviceError(std::ptr::null_mut()) };
            return Err(format!("rtcNewDevice failed: {}", error_name(code)));
        }
        let sink = Box::<ErrorSink>::default();
        let user = &*sink as *const ErrorSink as *mut c_void;
        // SAFETY: `raw` is a valid device; `user` points to the boxed sink,
        // whose address is stable and which outlives the callback registration
        // (`DeviceInner::drop` detaches it before the box is freed).
        unsafe { ffi::rtcSetDeviceErrorFunction(raw, Some(on_error), user) };
        let device = Device {
            inner: Arc::new(DeviceInner { raw, sink }),
        };
        // No query may run before the library's hit layout is known to fit.
        super::layout::check(&device)?;
        Ok(device)
    }

    /// The raw handle, valid while `self` lives.
    pub(super) fn raw(&self) -> ffi::RTCDevice {
        self.inner.raw
    }

    /// Drains the errors Embree reported since the last call.
    pub fn take_errors(&self) -> Vec<String> {
        self.inner.sink.take()
    }

    /// `Ok(())` when Embree reported nothing since the last check, else the
    /// collected messages joined, prefixed with `context`.
    pub fn check(&self, context: &str) -> Result<(), String> {
        let errors = self.take_errors();
        if errors.is_empty() {
            Ok(())
        } else {
            Err(format!("{context}: {}", errors.join("; ")))
        }
    }

    /// Whether the library traces 8-ray and 16-ray packets natively on this
    /// CPU (`RTC_DEVICE_PROPERTY_NATIVE_RAY8/16_SUPPORTED`): 16-wide needs the
    /// AVX-512 kernels, 8-wide the AVX/AVX2 ones. A packet width that is not
    /// native is still accepted, but emulated: Embree 3 splits it through its
    /// ray streams, Embree 4 (which has no streams) traces it ray by ray.
    pub fn native_packets(&self) -> NativePackets {
        let get = |p| {
            // SAFETY: `raw` is a valid device; reading a property has no side effects.
            unsafe { ffi::rtcGetDeviceProperty(self.raw(), p) != 0 }
        };
        NativePackets {
            ray8: get(ffi::RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED),
            ray16: get(ffi::RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED),
        }
    }

    /// Embree's version number, e.g. 31305 for 3.13.5.
    pub fn version(&self) -> i64 {
        // SAFETY: `raw` is a valid device; reading a property has no side effects.
        let v = unsafe { ffi::rtcGetDeviceProperty(self.raw(), ffi::RTC_DEVICE_PROPERTY_VERSION) };
        v as i64
    }
}
