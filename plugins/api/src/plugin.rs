//! The safe side of the ABI: the [`ForcePlugin`] trait a plugin author implements and the
//! [`Input`] of one call.

use crate::PortKind;

/// The inputs of one call, as the safe side of [`RawInput`].
///
/// [`RawInput`]: crate::RawInput
#[derive(Clone, Copy, Debug)]
pub struct Input<'a> {
    /// Time (s).
    pub t: f64,
    /// Port coordinates, concatenated in port order (m, rad).
    pub x: &'a [f64],
    /// Their rates (m/s, rad/s).
    pub xd: &'a [f64],
    /// The committed internal state (`n_state` values).
    pub state: &'a [f64],
}

/// A force element implemented in safe Rust; [`export_force_plugins!`] turns it into a
/// [`ForcePluginV1`] table.
///
/// The value made by [`ForcePlugin::create`] is the instance's *data*: it is immutable (every
/// method takes `&self`) and rebuildable from the parameters. Anything that evolves is declared
/// by [`ForcePlugin::n_state`] and kept by the host. Slices passed to the methods always have
/// the lengths the ports and `n_state` imply; the shims check that before calling. A panic in
/// any method is caught and reported to the host as a panic of that function.
///
/// [`export_force_plugins!`]: crate::export_force_plugins
/// [`ForcePluginV1`]: crate::ForcePluginV1
pub trait ForcePlugin: Send + Sync + Sized + 'static {
    /// Element name, unique within the library; no NUL bytes.
    const NAME: &'static str;
    /// Parameter names, in the order [`ForcePlugin::create`] receives the values; unique, no
    /// NUL bytes.
    const PARAMS: &'static [&'static str];
    /// The ports the element is attached to, in order; at least one.
    const PORTS: &'static [PortKind];
    /// True when [`ForcePlugin::jacobian`] is implemented; otherwise the host uses finite
    /// differences.
    const HAS_JACOBIAN: bool = false;
    /// False when the state never changes, so the host need not call
    /// [`ForcePlugin::commit`] (it keeps the state as it is). Leave it `true` whenever
    /// `commit` is overridden.
    const HAS_COMMIT: bool = true;

    /// Makes an instance from the parameter values, one per [`ForcePlugin::PARAMS`] entry.
    /// A rejected value is reported as an `Err` naming the parameter.
    fn create(params: &[f64]) -> Result<Self, String>;

    /// Number of internal state values (default none). Must only depend on the parameters.
    fn n_state(&self) -> usize {
        0
    }

    /// Writes the initial internal state into `state`, which arrives zero-filled (default:
    /// leave the zeros).
    fn init_state(&self, _state: &mut [f64]) {}

    /// `(t, x, x', state) => f`: the generalized forces on the ports (N, N m), `f.len() == x.len()`.
    fn eval(&self, input: &Input<'_>, f: &mut [f64]) -> Result<(), String>;

    /// `K = -df/dx`, `R = -df/dx'`, row-major `n x n`. Only called when
    /// [`ForcePlugin::HAS_JACOBIAN`] is true.
    fn jacobian(&self, _input: &Input<'_>, _k: &mut [f64], _r: &mut [f64]) -> Result<(), String> {
        Err(format!(
            "{} sets HAS_JACOBIAN but does not implement jacobian",
            Self::NAME
        ))
    }

    /// At an accepted step of length `h` (s) ending at `input`, writes the new internal state
    /// (default: unchanged). This is the only place the state advances. Only called when
    /// [`ForcePlugin::HAS_COMMIT`] is true.
    fn commit(&self, input: &Input<'_>, _h: f64, state_out: &mut [f64]) -> Result<(), String> {
        state_out.copy_from_slice(input.state);
        Ok(())
    }
}
