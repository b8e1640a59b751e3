//! The model part of a serialised FMU state: a versioned, pointer-free byte image
//! of parameters, inputs and internal states (little-endian f64). The FMI layer
//! wraps it in its own checked envelope.

use qualityrail_model::params::{Params, COEFFICIENTS};
use qualityrail_model::{Model, Operating, TyreState};

use qualityrail_model::kinematics::TransientSlip;

use crate::tyre_fmu::{Kinematic, TyreFmu};

/// Format version of the image; bump on any layout change.
/// Version 2 appends the kinematic mode: slip source (0/1), rolling radius (m),
/// relaxation length (m), low-speed damping (s/m), wheel_speed (rad/s), deformation (m).
const VERSION: u32 = 2;

/// Writes the image of an instance.
pub(crate) fn write(fmu: &TyreFmu) -> Vec<u8> {
    let state = fmu.state.to_vec();
    let mut out = Vec::with_capacity(16 + 8 * (COEFFICIENTS.len() + 4 + state.len()));
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.push(fmu.initialized as u8);
    out.extend_from_slice(&(COEFFICIENTS.len() as u32).to_le_bytes());
    for c in COEFFICIENTS {
        out.extend_from_slice(&(c.get)(&fmu.params).to_le_bytes());
    }
    for v in [fmu.op.slip, fmu.op.load_n, fmu.op.speed_mps, fmu.op.wetness] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&(state.len() as u32).to_le_bytes());
    for v in state {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let k = &fmu.kin;
    for v in [
        k.on as u8 as f64,
        k.slip.rolling_radius_m,
        k.slip.relaxation_length_m,
        k.slip.low_speed_damping_spm,
        k.wheel_speed,
        k.deformation_m,
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

struct Reader<'a> {
    bytes: &'a [u8],
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], String> {
        if self.bytes.len() < N {
            return Err("model state image is truncated".into());
        }
        let (head, rest) = self.bytes.split_at(N);
        self.bytes = rest;
        Ok(head.try_into().expect("length checked"))
    }
    fn u32(&mut self) -> Result<u32, String> {
        self.take::<4>().map(u32::from_le_bytes)
    }
    fn f64(&mut self) -> Result<f64, String> {
        self.take::<8>().map(f64::from_le_bytes)
    }
}

/// Reads an image written by [`write`] back into an instance, checking version,
/// counts and the parameter set. `base` supplies the parameter structure.
pub(crate) fn read(bytes: &[u8], base: &Params) -> Result<TyreFmu, String> {
    let mut r = Reader { bytes };
    let version = r.u32()?;
    if version != VERSION {
        return Err(format!("model state image version {version}, this FMU reads version {VERSION}"));
    }
    let initialized = match r.take::<1>()?[0] {
        0 => false,
        1 => true,
        other => return Err(format!("model state image has an invalid flag {other}")),
    };
    let n = r.u32()? as usize;
    if n != COEFFICIENTS.len() {
        return Err(format!("model state image has {n} coefficients, this FMU has {}", COEFFICIENTS.len()));
    }
    // Every scalar of Params is a coefficient, so all of `base` is overwritten.
    let mut params = base.clone();
    for c in COEFFICIENTS {
        (c.set)(&mut params, r.f64()?);
    }
    let op = Operating { slip: r.f64()?, load_n: r.f64()?, speed_mps: r.f64()?, wetness: r.f64()? };
    let m = r.u32()? as usize;
    let mut state = Vec::with_capacity(m.min(64));
    for _ in 0..m {
        state.push(r.f64()?);
    }
    let on = match r.f64()? {
        0.0 => false,
        1.0 => true,
        v => return Err(format!("model state image has an invalid slip source {v}")),
    };
    let slip = TransientSlip {
        rolling_radius_m: r.f64()?,
        relaxation_length_m: r.f64()?,
        low_speed_damping_spm: r.f64()?,
    };
    slip.validate().map_err(|e| format!("model state image kinematics: {e}"))?;
    let (wheel_speed, deformation_m) = (r.f64()?, r.f64()?);
    if !(wheel_speed.is_finite() && deformation_m.is_finite()) {
        return Err("model state image has a non-finite wheel speed or deformation".into());
    }
    let kin = Kinematic { on, slip, wheel_speed, deformation_m };
    if !r.bytes.is_empty() {
        return Err(format!("model state image has {} trailing bytes", r.bytes.len()));
    }
    let state = TyreState::from_slice(&state).ok_or("model state image has a malformed tyre state")?;
    let model = Model::new(params.clone()).map_err(|e| format!("model state image parameters: {e}"))?;
    // Nothing derived is stored: the restored instance computes it afresh.
    Ok(TyreFmu::from_parts(params, model, op, state, initialized, kin))
}
