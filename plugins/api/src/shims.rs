//! The `extern "C"` shims that put a safe [`ForcePlugin`] behind the table's function
//! pointers, checking the host's pointers and sizes before the safe methods see them.

use crate::guard::{drop_payload, guarded};
use crate::{ForcePlugin, Input, RawInput};
use std::ffi::{c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

fn n_coords<T: ForcePlugin>() -> usize {
    T::PORTS.iter().map(|p| p.size()).sum()
}

/// A slice from a host pointer, checked for null.
///
/// # Safety
///
/// Unless null, `ptr` must be valid for reads of `len` values for `'a`.
unsafe fn slice<'a>(ptr: *const f64, len: usize, what: &str) -> Result<&'a [f64], String> {
    if len == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(format!("{what} is null but should hold {len} values"));
    }
    // SAFETY: non-null and valid for `len` reads by the caller's promise.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// A mutable slice from a host pointer, checked for null.
///
/// # Safety
///
/// Unless null, `ptr` must be valid for reads and writes of `len` values for `'a` and not
/// aliased by anything else the call reads.
unsafe fn slice_mut<'a>(ptr: *mut f64, len: usize, what: &str) -> Result<&'a mut [f64], String> {
    if len == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(format!("{what} is null but should hold {len} values"));
    }
    // SAFETY: non-null, valid and unaliased by the caller's promise.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// The instance and the inputs of one call, checked against the element's sizes.
///
/// # Safety
///
/// `instance` must come from this element's `create` and not be destroyed; `input` must be
/// null or point to a `RawInput` whose arrays are valid for their lengths.
unsafe fn unpack<'a, T: ForcePlugin>(
    instance: *const c_void,
    input: *const RawInput,
) -> Result<(&'a T, Input<'a>), String> {
    if instance.is_null() {
        return Err("the instance is null".to_owned());
    }
    if input.is_null() {
        return Err("the input is null".to_owned());
    }
    // SAFETY: a live instance of `T` and a valid input, by the caller's promise.
    let (me, raw) = unsafe { (&*instance.cast::<T>(), &*input) };
    let n = n_coords::<T>();
    if raw.n != n {
        return Err(format!(
            "{} expects {n} port coordinates, got {}",
            T::NAME,
            raw.n
        ));
    }
    let n_state = me.n_state();
    if raw.n_state != n_state {
        return Err(format!(
            "{} expects {n_state} state values, got {}",
            T::NAME,
            raw.n_state
        ));
    }
    // SAFETY: lengths as the caller promised.
    let input = unsafe {
        Input {
            t: raw.t,
            x: slice(raw.x, n, "x")?,
            xd: slice(raw.xd, n, "xd")?,
            state: slice(raw.state, n_state, "state")?,
        }
    };
    Ok((me, input))
}

/// See [`CreateFn`](crate::CreateFn).
///
/// # Safety
///
/// As the crate-level contract for `create`.
pub unsafe extern "C" fn shim_create<T: ForcePlugin>(
    params: *const f64,
    n_params: usize,
    out_instance: *mut *mut c_void,
    err: *mut c_char,
    err_cap: usize,
) -> i32 {
    // SAFETY: the host's pointers are valid for the lengths it passes.
    unsafe {
        guarded(err, err_cap, || {
            if out_instance.is_null() {
                return Err("out_instance is null".to_owned());
            }
            if n_params != T::PARAMS.len() {
                return Err(format!(
                    "{} expects {} parameters, got {n_params}",
                    T::NAME,
                    T::PARAMS.len()
                ));
            }
            let params = slice(params, n_params, "params")?;
            let me = T::create(params)?;
            out_instance.write(Box::into_raw(Box::new(me)).cast::<c_void>());
            Ok(())
        })
    }
}

/// See [`DestroyFn`](crate::DestroyFn).
///
/// # Safety
///
/// `instance` must be null or come from this element's `create`, and not be used again.
pub unsafe extern "C" fn shim_destroy<T: ForcePlugin>(instance: *mut c_void) {
    if instance.is_null() {
        return;
    }
    // SAFETY: made by `Box::into_raw` in `shim_create::<T>`, freed only here, once.
    let me = unsafe { Box::from_raw(instance.cast::<T>()) };
    if let Err(payload) = catch_unwind(AssertUnwindSafe(move || drop(me))) {
        drop_payload(payload);
    }
}

/// See [`NStateFn`](crate::NStateFn).
///
/// # Safety
///
/// As the crate-level contract for `n_state`.
pub unsafe extern "C" fn shim_n_state<T: ForcePlugin>(
    instance: *const c_void,
    out: *mut usize,
    err: *mut c_char,
    err_cap: usize,
) -> i32 {
    // SAFETY: a live instance and a valid `out`, by the contract.
    unsafe {
        guarded(err, err_cap, || {
            if instance.is_null() || out.is_null() {
                return Err("null instance or output".to_owned());
            }
            out.write((*instance.cast::<T>()).n_state());
            Ok(())
        })
    }
}

/// See [`InitStateFn`](crate::InitStateFn).
///
/// # Safety
///
/// As the crate-level contract for `init_state`.
pub unsafe extern "C" fn shim_init_state<T: ForcePlugin>(
    instance: *const c_void,
    state: *mut f64,
    n_state: usize,
    err: *mut c_char,
    err_cap: usize,
) -> i32 {
    // SAFETY: a live instance and a valid state array, by the contract.
    unsafe {
        guarded(err, err_cap, || {
            if instance.is_null() {
                return Err("the instance is null".to_owned());
            }
            let me = &*instance.cast::<T>();
            if n_state != me.n_state() {
                return Err(format!(
                    "{} expects {} state values, got {n_state}",
                    T::NAME,
                    me.n_state()
                ));
            }
            me.init_state(slice_mut(state, n_state, "state")?);
            Ok(())
        })
    }
}

/// See [`EvalFn`](crate::EvalFn).
///
/// # Safety
///
/// As the crate-level contract for `eval`.
pub unsafe extern "C" fn shim_eval<T: ForcePlugin>(
    instance: *const c_void,
    input: *const RawInput,
    f_out: *mut f64,
    err: *mut c_char,
    err_cap: usize,
) -> i32 {
    // SAFETY: a live instance, a valid input and output, by the contract.
    unsafe {
        guarded(err, err_cap, || {
            let (me, input) = unpack::<T>(instance, input)?;
            let f = slice_mut(f_out, input.x.len(), "f_out")?;
            me.eval(&input, f)
        })
    }
}

/// See [`JacobianFn`](crate::JacobianFn).
///
/// # Safety
///
/// As the crate-level contract for `jacobian`.
pub unsafe extern "C" fn shim_jacobian<T: ForcePlugin>(
    instance: *const c_void,
    input: *const RawInput,
    k_out: *mut f64,
    r_out: *mut f64,
    err: *mut c_char,
    err_cap: usize,
) -> i32 {
    // SAFETY: a live instance, a valid input and outputs, by the contract.
    unsafe {
        guarded(err, err_cap, || {
            let (me, input) = unpack::<T>(instance, input)?;
            let nn = input.x.len() * input.x.len();
            let k = slice_mut(k_out, nn, "k_out")?;
            let r = slice_mut(r_out, nn, "r_out")?;
            me.jacobian(&input, k, r)
        })
    }
}

/// See [`CommitFn`](crate::CommitFn).
///
/// # Safety
///
/// As the crate-level contract for `commit`.
pub unsafe extern "C" fn shim_commit<T: ForcePlugin>(
    instance: *const c_void,
    input: *const RawInput,
    h: f64,
    state_out: *mut f64,
    err: *mut c_char,
    err_cap: usize,
) -> i32 {
    // SAFETY: a live instance, a valid input and output, by the contract.
    unsafe {
        guarded(err, err_cap, || {
            let (me, input) = unpack::<T>(instance, input)?;
            let out = slice_mut(state_out, input.state.len(), "state_out")?;
            me.commit(&input, h, out)
        })
    }
}
