//! The FMI 2.0 C API (`fmi2Functions.h` of the FMI standard, version 2.0.x): every function an
//! FMU for Model Exchange and Co-Simulation exports, over one [`Instance`].
//!
//! # Safety
//!
//! Each function is called by an FMI importer with the pointers the standard describes: `c` a
//! component this library returned from `fmi2Instantiate` and not yet freed, arrays of the
//! given lengths, strings NUL-terminated. Null pointers and unknown value references are
//! reported as `fmi2Error`, never dereferenced. No panic crosses the boundary: the functions do
//! no arithmetic that can panic on any input (slices are indexed after their lengths are
//! checked).
//!
//! Mode checks follow the standard's state machine loosely: values can be read in any mode,
//! parameters set only before `fmi2ExitInitializationMode`, inputs at any time before
//! `fmi2Terminate`.

#![allow(non_snake_case, non_camel_case_types, clippy::missing_safety_doc)]

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::path::PathBuf;

use crate::data::FmuData;
use crate::description::{Layout, Variable};
use crate::expm::expm;

/// `fmi2Status`.
pub type fmi2Status = c_int;
/// `fmi2OK`.
pub const FMI2_OK: fmi2Status = 0;
/// `fmi2Warning`.
pub const FMI2_WARNING: fmi2Status = 1;
/// `fmi2Discard`.
pub const FMI2_DISCARD: fmi2Status = 2;
/// `fmi2Error`.
pub const FMI2_ERROR: fmi2Status = 3;
/// `fmi2Fatal`.
pub const FMI2_FATAL: fmi2Status = 4;

/// `fmi2Boolean`.
pub type fmi2Boolean = c_int;
/// `fmi2ValueReference`.
pub type fmi2ValueReference = c_uint;
/// `fmi2Component`.
pub type fmi2Component = *mut c_void;
/// `fmi2String`.
pub type fmi2String = *const c_char;

/// `fmi2CallbackLogger`: `(env, instanceName, status, category, message, ...)`, a printf
/// format in `message`.
pub type fmi2CallbackLogger =
    Option<unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...)>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    /// The logger.
    pub logger: fmi2CallbackLogger,
    /// `allocateMemory` (not used: `canNotUseMemoryManagementFunctions`).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory` (not used).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished` (not used: no asynchronous steps).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, fmi2Status)>,
    /// The importer's environment, passed back to the logger.
    pub component_environment: *mut c_void,
}

/// `fmi2EventInfo`.
#[repr(C)]
pub struct fmi2EventInfo {
    /// `newDiscreteStatesNeeded`.
    pub new_discrete_states_needed: fmi2Boolean,
    /// `terminateSimulation`.
    pub terminate_simulation: fmi2Boolean,
    /// `nominalsOfContinuousStatesChanged`.
    pub nominals_changed: fmi2Boolean,
    /// `valuesOfContinuousStatesChanged`.
    pub values_changed: fmi2Boolean,
    /// `nextEventTimeDefined`.
    pub next_event_time_defined: fmi2Boolean,
    /// `nextEventTime`.
    pub next_event_time: f64,
}

/// Where an instance is in the FMI state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Initialization,
    Running,
    Terminated,
}

/// One FMU instance: the model, its state, input and time.
pub struct Instance {
    name: CString,
    logger: fmi2CallbackLogger,
    environment: *mut c_void,
    logging: bool,
    co_simulation: bool,
    data: FmuData,
    layout: Layout,
    s: Vec<f64>,
    u: Vec<f64>,
    time: f64,
    mode: Mode,
    /// `(h, Φ, Γ)` of the last Co-Simulation step size.
    step: Option<(f64, Vec<f64>, Vec<f64>)>,
}

impl Instance {
    fn log(&self, status: fmi2Status, message: &str) {
        if status == FMI2_OK && !self.logging {
            return;
        }
        log_to(self.logger, self.environment, &self.name, status, message);
    }

    fn fail(&self, message: &str) -> fmi2Status {
        self.log(FMI2_ERROR, message);
        FMI2_ERROR
    }

    /// `ṡ = A s + B u`.
    fn derivatives(&self) -> Vec<f64> {
        let Layout { n, m, .. } = self.layout;
        (0..n)
            .map(|i| {
                let a = &self.data.a[i * n..(i + 1) * n];
                let b = &self.data.b[i * m..(i + 1) * m];
                dot(a, &self.s) + dot(b, &self.u)
            })
            .collect()
    }

    /// `y_k = C_k s + D_k u`.
    fn output(&self, k: usize) -> f64 {
        let Layout { n, m, .. } = self.layout;
        dot(&self.data.c[k * n..(k + 1) * n], &self.s)
            + dot(&self.data.d[k * m..(k + 1) * m], &self.u)
    }

    fn matrix(&self, which: usize) -> &Vec<f64> {
        match which {
            0 => &self.data.a,
            1 => &self.data.b,
            2 => &self.data.c,
            _ => &self.data.d,
        }
    }

    fn get(&self, vr: usize, derivatives: &mut Option<Vec<f64>>) -> Option<f64> {
        Some(match self.layout.variable(vr)? {
            Variable::State(k) => self.s[k],
            Variable::Derivative(k) => derivatives.get_or_insert_with(|| self.derivatives())[k],
            Variable::Input(k) => self.u[k],
            Variable::Output(k) => self.output(k),
            Variable::Parameter(w, k) => self.matrix(w)[k],
        })
    }

    fn set(&mut self, vr: usize, value: f64) -> Result<(), String> {
        let before_run = matches!(self.mode, Mode::Instantiated | Mode::Initialization);
        match self.layout.variable(vr) {
            None => Err(format!("unknown value reference {vr}")),
            Some(Variable::State(k)) if before_run => {
                self.s[k] = value;
                Ok(())
            }
            Some(Variable::Input(k)) if self.mode != Mode::Terminated => {
                self.u[k] = value;
                Ok(())
            }
            Some(Variable::Parameter(w, k)) if before_run => {
                let m = match w {
                    0 => &mut self.data.a,
                    1 => &mut self.data.b,
                    2 => &mut self.data.c,
                    _ => &mut self.data.d,
                };
                m[k] = value;
                self.step = None;
                Ok(())
            }
            Some(v) => Err(format!(
                "value reference {vr} ({v:?}) cannot be set in mode {:?}",
                self.mode
            )),
        }
    }

    /// One Co-Simulation step of `h` with the input held (see the crate doc).
    fn do_step(&mut self, h: f64) -> Result<(), String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("communication step size {h} is not positive"));
        }
        let Layout { n, m, .. } = self.layout;
        let fresh = match &self.step {
            Some((h0, _, _)) => *h0 != h,
            None => true,
        };
        if fresh {
            let size = n + m;
            let mut aug = vec![0.0; size * size];
            for i in 0..n {
                for j in 0..n {
                    aug[i * size + j] = self.data.a[i * n + j] * h;
                }
                for j in 0..m {
                    aug[i * size + n + j] = self.data.b[i * m + j] * h;
                }
            }
            let e = expm(&aug, size).ok_or("the matrix exponential failed (non-finite A or B)")?;
            let phi: Vec<f64> = (0..n * n).map(|k| e[(k / n) * size + k % n]).collect();
            let gamma: Vec<f64> = (0..n * m).map(|k| e[(k / m) * size + n + k % m]).collect();
            self.step = Some((h, phi, gamma));
        }
        let Some((_, phi, gamma)) = &self.step else {
            return Err("no step matrices".into());
        };
        let s: Vec<f64> = (0..n)
            .map(|i| {
                dot(&phi[i * n..(i + 1) * n], &self.s) + dot(&gamma[i * m..(i + 1) * m], &self.u)
            })
            .collect();
        self.s = s;
        self.time += h;
        Ok(())
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn log_to(
    logger: fmi2CallbackLogger,
    environment: *mut c_void,
    name: &CStr,
    status: fmi2Status,
    message: &str,
) {
    let Some(logger) = logger else { return };
    let category: &CStr = if status == FMI2_OK {
        c"logAll"
    } else {
        c"logStatusError"
    };
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // SAFETY: the importer's logger, with NUL-terminated strings that outlive the call; the
    // message goes through "%s" so that a '%' in it is not a format directive.
    unsafe {
        logger(
            environment,
            name.as_ptr(),
            status,
            category.as_ptr(),
            c"%s".as_ptr(),
            text.as_ptr(),
        );
    }
}

/// The instance behind a component pointer.
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    // SAFETY: `c` is null or a pointer from `fmi2Instantiate` (module doc).
    unsafe { (c as *mut Instance).as_mut() }
}

/// A slice from an importer's array, empty when `n` is zero.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    // SAFETY: a non-null array of `n` elements (module doc).
    (!p.is_null()).then(|| unsafe { std::slice::from_raw_parts(p, n) })
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    // SAFETY: as `slice`.
    (!p.is_null()).then(|| unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// The directory of a `file:` URI (`file:///tmp/x/resources`, `file:/C:/x`, percent-encoded).
pub fn resource_directory(uri: &str) -> Option<PathBuf> {
    let rest = uri
        .strip_prefix("file://")
        .or_else(|| uri.strip_prefix("file:"))?;
    let rest = rest.strip_prefix("localhost").unwrap_or(rest);
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let path = String::from_utf8(out).ok()?;
    // "/C:/x" on Windows is "C:/x".
    let path = match path.as_bytes() {
        [b'/', d, b':', ..] if d.is_ascii_alphabetic() && cfg!(windows) => path[1..].to_string(),
        _ => path,
    };
    Some(PathBuf::from(path))
}

/// Reads a string argument, or `None` for a null pointer or invalid UTF-8.
unsafe fn string<'a>(s: fmi2String) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: a NUL-terminated string (module doc).
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

// ---------------------------------------------------------------------------------------------
// Common functions.

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    _n_categories: usize,
    _categories: *const fmi2String,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    i.logging = logging_on != 0;
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: c_int,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: a valid callback structure or null (module doc).
    let (logger, environment) = match unsafe { functions.as_ref() } {
        Some(f) => (f.logger, f.component_environment),
        None => (None, std::ptr::null_mut()),
    };
    let name =
        CString::new(unsafe { string(instance_name) }.unwrap_or("hexaflex")).unwrap_or_default();
    let fail = |message: &str| {
        log_to(logger, environment, &name, FMI2_ERROR, message);
        std::ptr::null_mut()
    };
    let co_simulation = match fmu_type {
        0 => false,
        1 => true,
        t => return fail(&format!("unknown fmuType {t}")),
    };
    let Some(uri) = (unsafe { string(resource_location) }) else {
        return fail("no fmuResourceLocation: the model data is in the FMU's resources/");
    };
    let Some(dir) = resource_directory(uri) else {
        return fail(&format!("fmuResourceLocation `{uri}` is not a file: URI"));
    };
    let file = dir.join("hexaflex.txt");
    let text = match std::fs::read_to_string(&file) {
        Ok(t) => t,
        Err(e) => return fail(&format!("cannot read {}: {e}", file.display())),
    };
    let data = match FmuData::parse(&text) {
        Ok(d) => d,
        Err(e) => return fail(&e),
    };
    let given = unsafe { string(guid) }.unwrap_or("");
    if given != data.guid {
        return fail(&format!(
            "GUID `{given}` is not this FMU's `{}` (modelDescription.xml and resources/ disagree)",
            data.guid
        ));
    }
    let layout = Layout::of(&data);
    let instance = Instance {
        name,
        logger,
        environment,
        logging: logging_on != 0,
        co_simulation,
        layout,
        s: vec![0.0; layout.n],
        u: vec![0.0; layout.m],
        time: 0.0,
        mode: Mode::Instantiated,
        step: None,
        data,
    };
    Box::into_raw(Box::new(instance)) as fmi2Component
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: `c` came from `Box::into_raw` in `fmi2Instantiate` and is freed once.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: fmi2Boolean,
    _stop_time: f64,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    if i.mode != Mode::Instantiated {
        return i.fail("fmi2SetupExperiment after initialization");
    }
    i.time = start_time;
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    i.mode = Mode::Initialization;
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    i.mode = Mode::Running;
    i.log(
        FMI2_OK,
        &format!(
            "{} ({}) initialised: {} states, {} inputs, {} outputs",
            i.data.name,
            if i.co_simulation {
                "Co-Simulation"
            } else {
                "Model Exchange"
            },
            i.layout.n,
            i.layout.m,
            i.layout.p
        ),
    );
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    i.mode = Mode::Terminated;
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    i.s.iter_mut().for_each(|v| *v = 0.0);
    i.u.iter_mut().for_each(|v| *v = 0.0);
    i.time = 0.0;
    i.mode = Mode::Instantiated;
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    let (Some(vr), Some(value)) = (unsafe { slice(vr, nvr) }, unsafe { slice_mut(value, nvr) })
    else {
        return i.fail("fmi2GetReal: null array");
    };
    let mut derivatives = None;
    for (r, v) in vr.iter().zip(value.iter_mut()) {
        match i.get(*r as usize, &mut derivatives) {
            Some(x) => *v = x,
            None => return i.fail(&format!("fmi2GetReal: unknown value reference {r}")),
        }
    }
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    let (Some(vr), Some(value)) = (unsafe { slice(vr, nvr) }, unsafe { slice(value, nvr) }) else {
        return i.fail("fmi2SetReal: null array");
    };
    for (r, v) in vr.iter().zip(value) {
        if let Err(e) = i.set(*r as usize, *v) {
            return i.fail(&format!("fmi2SetReal: {e}"));
        }
    }
    FMI2_OK
}

/// The Integer, Boolean and String getters and setters: this FMU has no such variables, so
/// any value reference is unknown (an empty request succeeds).
macro_rules! no_variables {
    ($($name:ident($ty:ty)),* $(,)?) => {$(
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            _vr: *const fmi2ValueReference,
            nvr: usize,
            _value: $ty,
        ) -> fmi2Status {
            let Some(i) = (unsafe { instance(c) }) else {
                return FMI2_ERROR;
            };
            if nvr == 0 {
                return FMI2_OK;
            }
            i.fail(concat!(stringify!($name), ": this FMU has only Real variables"))
        }
    )*};
}

no_variables!(
    fmi2GetInteger(*mut c_int),
    fmi2GetBoolean(*mut fmi2Boolean),
    fmi2GetString(*mut fmi2String),
    fmi2SetInteger(*const c_int),
    fmi2SetBoolean(*const fmi2Boolean),
    fmi2SetString(*const fmi2String),
);

/// Functions of capabilities the modelDescription does not declare (FMU state, directional
/// derivatives, input derivatives, asynchronous steps): each reports an error.
macro_rules! not_supported {
    ($($name:ident($($arg:ident: $ty:ty),*)),* $(,)?) => {$(
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: fmi2Component, $($arg: $ty),*) -> fmi2Status {
            $(let _ = $arg;)*
            if let Some(i) = unsafe { instance(c) } {
                i.fail(concat!(stringify!($name), " is not supported by this FMU"));
            }
            FMI2_ERROR
        }
    )*};
}

not_supported!(
    fmi2GetFMUstate(state: *mut *mut c_void),
    fmi2SetFMUstate(state: *mut c_void),
    fmi2FreeFMUstate(state: *mut *mut c_void),
    fmi2SerializedFMUstateSize(state: *mut c_void, size: *mut usize),
    fmi2SerializeFMUstate(state: *mut c_void, bytes: *mut c_char, size: usize),
    fmi2DeSerializeFMUstate(bytes: *const c_char, size: usize, state: *mut *mut c_void),
    fmi2GetDirectionalDerivative(
        unknown: *const fmi2ValueReference,
        n_unknown: usize,
        known: *const fmi2ValueReference,
        n_known: usize,
        dv_known: *const f64,
        dv_unknown: *mut f64
    ),
    fmi2SetRealInputDerivatives(
        vr: *const fmi2ValueReference,
        nvr: usize,
        order: *const c_int,
        value: *const f64
    ),
    fmi2GetRealOutputDerivatives(
        vr: *const fmi2ValueReference,
        nvr: usize,
        order: *const c_int,
        value: *mut f64
    ),
    fmi2CancelStep(),
    fmi2GetStatus(kind: c_int, value: *mut fmi2Status),
    fmi2GetIntegerStatus(kind: c_int, value: *mut c_int),
    fmi2GetBooleanStatus(kind: c_int, value: *mut fmi2Boolean),
    fmi2GetStringStatus(kind: c_int, value: *mut fmi2String),
);

// ---------------------------------------------------------------------------------------------
// Model Exchange.

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    if unsafe { instance(c) }.is_none() {
        return FMI2_ERROR;
    }
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    // SAFETY: the importer's event info structure (module doc).
    let Some(info) = (unsafe { info.as_mut() }) else {
        return i.fail("fmi2NewDiscreteStates: null eventInfo");
    };
    *info = fmi2EventInfo {
        new_discrete_states_needed: 0,
        terminate_simulation: 0,
        nominals_changed: 0,
        values_changed: 0,
        next_event_time_defined: 0,
        next_event_time: 0.0,
    };
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    if unsafe { instance(c) }.is_none() {
        return FMI2_ERROR;
    }
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    if unsafe { instance(c) }.is_none() {
        return FMI2_ERROR;
    }
    // SAFETY: the importer's flags, or null (module doc).
    unsafe {
        if let Some(e) = enter_event_mode.as_mut() {
            *e = 0;
        }
        if let Some(t) = terminate_simulation.as_mut() {
            *t = 0;
        }
    }
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: f64) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    i.time = time;
    FMI2_OK
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const f64,
    nx: usize,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    match unsafe { slice(x, nx) } {
        Some(x) if nx == i.layout.n => {
            i.s.copy_from_slice(x);
            FMI2_OK
        }
        _ => i.fail(&format!(
            "fmi2SetContinuousStates: {nx} states given, the model has {}",
            i.layout.n
        )),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut f64,
    nx: usize,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    match unsafe { slice_mut(x, nx) } {
        Some(x) if nx == i.layout.n => {
            x.copy_from_slice(&i.s);
            FMI2_OK
        }
        _ => i.fail("fmi2GetContinuousStates: wrong number of states"),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    dx: *mut f64,
    nx: usize,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    match unsafe { slice_mut(dx, nx) } {
        Some(dx) if nx == i.layout.n => {
            dx.copy_from_slice(&i.derivatives());
            FMI2_OK
        }
        _ => i.fail("fmi2GetDerivatives: wrong number of states"),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    _indicators: *mut f64,
    ni: usize,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    if ni == 0 {
        FMI2_OK
    } else {
        i.fail("fmi2GetEventIndicators: the model has no event indicators")
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut f64,
    nx: usize,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    match unsafe { slice_mut(x_nominal, nx) } {
        Some(x) if nx == i.layout.n => {
            x.iter_mut().for_each(|v| *v = 1.0);
            FMI2_OK
        }
        _ => i.fail("fmi2GetNominalsOfContinuousStates: wrong number of states"),
    }
}

// ---------------------------------------------------------------------------------------------
// Co-Simulation.

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    if i.mode != Mode::Running {
        return i.fail("fmi2DoStep outside the step mode");
    }
    i.time = current_communication_point;
    match i.do_step(communication_step_size) {
        Ok(()) => FMI2_OK,
        Err(e) => i.fail(&format!("fmi2DoStep: {e}")),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> fmi2Status {
    let Some(i) = (unsafe { instance(c) }) else {
        return FMI2_ERROR;
    };
    // fmi2LastSuccessfulTime = 2.
    // SAFETY: the importer's output, or null (module doc).
    match (kind, unsafe { value.as_mut() }) {
        (2, Some(v)) => {
            *v = i.time;
            FMI2_OK
        }
        _ => {
            i.fail("fmi2GetRealStatus: only fmi2LastSuccessfulTime is available");
            FMI2_DISCARD
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_become_paths() {
        assert_eq!(
            resource_directory("file:///tmp/a%20b/resources"),
            Some(PathBuf::from("/tmp/a b/resources"))
        );
        assert_eq!(
            resource_directory("file://localhost/x"),
            Some(PathBuf::from("/x"))
        );
        assert_eq!(resource_directory("file:/x/y"), Some(PathBuf::from("/x/y")));
        assert_eq!(resource_directory("http://x"), None);
        assert_eq!(resource_directory("file:///bad%zz"), None);
    }
}
