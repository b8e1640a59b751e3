//! FMU states (`fmi2GetFMUstate` & co.) and their pointer-free serialised form.
//!
//! An [`FmuState`] holds a clone of the model and the layer's own state
//! ([`LayerState`]: machine state, time, start and stop time).
//!
//! Serialised image (all integers little-endian, floats as IEEE-754 bit patterns):
//!
//! | offset | size | content |
//! |---|---|---|
//! | 0 | 8 | magic `FMI2EXPS` |
//! | 8 | 2 | format version ([`FORMAT_VERSION`]) |
//! | 10 | 2 | flags, 0 |
//! | 12 | 8 | total length of the image in bytes, checksum included |
//! | 20 | 4 + n | model identifier: length n, UTF-8 bytes |
//! | … | 4 + g | GUID given to `fmi2Instantiate`: length g, UTF-8 bytes |
//! | … | 1 | machine state code ([`MachineState::code`]) |
//! | … | 1 | stop time defined (0 or 1) |
//! | … | 8 | time |
//! | … | 8 | start time |
//! | … | 8 | stop time (0 when undefined) |
//! | … | 8 + p | model payload (`CoSimModel::serialize_state`): length p, bytes |
//! | end − 8 | 8 | FNV-1a 64 checksum of all preceding bytes |

use crate::state_machine::MachineState;
use crate::variables::ModelInterface;

/// First bytes of every serialised FMU state of this layer.
pub const MAGIC: [u8; 8] = *b"FMI2EXPS";
/// Version of the serialised format written by this layer.
pub const FORMAT_VERSION: u16 = 1;

/// Bytes of the fixed header: magic, version, flags, total length.
const HEADER_LEN: usize = 8 + 2 + 2 + 8;
const CHECKSUM_LEN: usize = 8;
/// Machine state, stop flag, time, start, stop.
const LAYER_LEN: usize = 1 + 1 + 8 + 8 + 8;

/// The layer's part of an instance state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerState {
    /// State of the FMI state machine.
    pub machine: MachineState,
    /// Current communication point (s).
    pub time: f64,
    /// Start time from `fmi2SetupExperiment` (s).
    pub start_time: f64,
    /// Stop time from `fmi2SetupExperiment`, if it was defined (s).
    pub stop_time: Option<f64>,
}

impl LayerState {
    /// The state right after `fmi2Instantiate`.
    pub const fn instantiated() -> LayerState {
        LayerState {
            machine: MachineState::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
        }
    }
}

const STATE_MAGIC: u64 = u64::from_le_bytes(*b"fmustate");

/// What an `fmi2FMUstate` points to: a snapshot of one instance.
#[repr(C)]
pub struct FmuState<M> {
    /// [`STATE_MAGIC`] while alive; checked before the pointer is used.
    magic: u64,
    /// The interface of the model type that made it; checked before `model` is touched.
    interface: *const ModelInterface,
    /// The layer's state.
    pub layer: LayerState,
    /// A clone of the model.
    pub model: M,
    /// The serialised image, once `fmi2SerializedFMUstateSize` computed it, so that
    /// `fmi2SerializeFMUstate` writes exactly the announced bytes.
    pub(crate) image: Option<Vec<u8>>,
}

impl<M> FmuState<M> {
    /// A new state of a model with `interface`.
    pub fn new(interface: &'static ModelInterface, layer: LayerState, model: M) -> FmuState<M> {
        FmuState {
            magic: STATE_MAGIC,
            interface,
            layer,
            model,
            image: None,
        }
    }

    /// Move to the heap and return the opaque pointer.
    pub fn into_raw(self) -> *mut std::ffi::c_void {
        Box::into_raw(Box::new(self)).cast()
    }

    /// Borrow the state behind `ptr`, if it looks like one of this model type.
    ///
    /// # Safety
    /// `ptr` must be null or point to readable memory of at least 16 bytes; if the
    /// check passes it must be a live pointer returned by [`FmuState::into_raw`].
    pub unsafe fn from_raw<'a>(
        ptr: *mut std::ffi::c_void,
        interface: &'static ModelInterface,
    ) -> Option<&'a mut FmuState<M>> {
        if ptr.is_null() || !ptr.cast::<u64>().is_aligned() {
            return None;
        }
        let state = ptr.cast::<FmuState<M>>();
        // SAFETY: the caller guarantees 16 readable bytes; `magic` and `interface`
        // are the first two fields of this repr(C) struct and are read before
        // anything that depends on `M` is touched.
        let (magic, owner) = unsafe { ((*state).magic, (*state).interface) };
        if magic != STATE_MAGIC || !std::ptr::eq(owner, interface) {
            return None;
        }
        // SAFETY: magic and interface match, so this is a live `FmuState<M>`.
        Some(unsafe { &mut *state })
    }

    /// Free a state made by [`FmuState::into_raw`].
    ///
    /// # Safety
    /// `ptr` must come from [`FmuState::into_raw`] of this `M`, not freed before and
    /// not used afterwards.
    pub unsafe fn free_raw(ptr: *mut std::ffi::c_void) {
        let state = ptr.cast::<FmuState<M>>();
        // SAFETY: per the contract, a live box of `FmuState<M>`.
        unsafe {
            (*state).magic = 0;
            drop(Box::from_raw(state));
        }
    }
}

/// FNV-1a 64-bit hash.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Size of the image [`serialize`] writes for these parts.
pub fn serialized_size(identifier: &str, guid: &str, payload_len: usize) -> usize {
    HEADER_LEN + 4 + identifier.len() + 4 + guid.len() + LAYER_LEN + 8 + payload_len + CHECKSUM_LEN
}

fn put_str(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

/// Write the image of an FMU state.
pub fn serialize(identifier: &str, guid: &str, layer: &LayerState, payload: &[u8]) -> Vec<u8> {
    let size = serialized_size(identifier, guid, payload.len());
    let mut out = Vec::with_capacity(size);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&(size as u64).to_le_bytes());
    put_str(&mut out, identifier);
    put_str(&mut out, guid);
    out.push(layer.machine.code());
    out.push(u8::from(layer.stop_time.is_some()));
    out.extend_from_slice(&layer.time.to_bits().to_le_bytes());
    out.extend_from_slice(&layer.start_time.to_bits().to_le_bytes());
    out.extend_from_slice(&layer.stop_time.unwrap_or(0.0).to_bits().to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let checksum = fnv1a64(&out);
    out.extend_from_slice(&checksum.to_le_bytes());
    debug_assert_eq!(out.len(), size);
    out
}

/// A checked image: the layer state and the model payload.
#[derive(Debug, PartialEq)]
pub struct Decoded<'a> {
    /// The layer's state.
    pub layer: LayerState,
    /// The model's bytes, for `CoSimModel::deserialize_state`.
    pub payload: &'a [u8],
}

/// Bounds-checked reader.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(format!("serialized FMU state is truncated (in {what})")),
        }
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], String> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N, what)?);
        Ok(a)
    }

    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64(what)?))
    }

    fn str(&mut self, what: &str) -> Result<&'a [u8], String> {
        let n = self.u32(what)? as usize;
        self.take(n, what)
    }
}

/// Check an image against this FMU (magic, version, length, model identifier, GUID,
/// checksum, layer fields) and return its parts. Every mismatch is an `Err` message.
pub fn deserialize<'a>(
    bytes: &'a [u8],
    identifier: &str,
    guid: &str,
) -> Result<Decoded<'a>, String> {
    if bytes.len() < HEADER_LEN {
        return Err(format!(
            "serialized FMU state has {} bytes, too short for a header",
            bytes.len()
        ));
    }
    let mut r = Reader { bytes, pos: 0 };
    let magic: [u8; 8] = r.array("magic")?;
    if magic != MAGIC {
        return Err("not a serialized FMU state of this FMU type (wrong magic bytes)".into());
    }
    let version = u16::from_le_bytes(r.array("version")?);
    if version != FORMAT_VERSION {
        return Err(format!("serialized FMU state has format version {version}, this FMU reads version {FORMAT_VERSION}"));
    }
    let flags = u16::from_le_bytes(r.array("flags")?);
    if flags != 0 {
        return Err(format!(
            "serialized FMU state has unknown flags {flags:#06x}"
        ));
    }
    let total = r.u64("length")?;
    if total != bytes.len() as u64 {
        return Err(format!(
            "serialized FMU state says it has {total} bytes but {} were given",
            bytes.len()
        ));
    }
    let id = r.str("model identifier")?;
    if id != identifier.as_bytes() {
        return Err(format!(
            "serialized FMU state is of model \"{}\", this FMU is \"{identifier}\"",
            String::from_utf8_lossy(id)
        ));
    }
    let g = r.str("GUID")?;
    if g != guid.as_bytes() {
        return Err(format!(
            "serialized FMU state has GUID \"{}\", this instance has GUID \"{guid}\"",
            String::from_utf8_lossy(g)
        ));
    }
    let [code, stop_defined] = r.array("layer state")?;
    let time = r.f64("time")?;
    let start_time = r.f64("start time")?;
    let stop_time = r.f64("stop time")?;
    let payload_len = r.u64("payload length")?;
    let payload_len = usize::try_from(payload_len)
        .map_err(|_| "serialized FMU state: payload too long".to_string())?;
    let payload = r.take(payload_len, "model payload")?;
    let body_end = r.pos;
    let checksum = r.u64("checksum")?;
    if r.pos != bytes.len() {
        return Err(format!(
            "serialized FMU state has {} stray bytes after the checksum",
            bytes.len() - r.pos
        ));
    }
    let actual = fnv1a64(&bytes[..body_end]);
    if checksum != actual {
        return Err(format!(
            "serialized FMU state is corrupted (checksum {checksum:#018x}, computed {actual:#018x})"
        ));
    }
    let machine = MachineState::from_code(code)
        .filter(|s| !matches!(s, MachineState::Fatal | MachineState::StepInProgress))
        .ok_or_else(|| format!("serialized FMU state has an invalid machine state code {code}"))?;
    let stop_time = match stop_defined {
        0 => None,
        1 => Some(stop_time),
        other => {
            return Err(format!(
                "serialized FMU state has an invalid stop-time flag {other}"
            ))
        }
    };
    if !time.is_finite() || !start_time.is_finite() || stop_time.is_some_and(|s| !s.is_finite()) {
        return Err("serialized FMU state has a non-finite time".into());
    }
    Ok(Decoded {
        layer: LayerState {
            machine,
            time,
            start_time,
            stop_time,
        },
        payload,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ID: &str = "Toy";
    const GUID: &str = "{1234-abcd}";

    fn layer() -> LayerState {
        LayerState {
            machine: MachineState::StepComplete,
            time: 1.25,
            start_time: 0.5,
            stop_time: Some(10.0),
        }
    }

    fn image() -> Vec<u8> {
        serialize(ID, GUID, &layer(), b"model payload \x00\xff")
    }

    /// Recompute the checksum after editing `bytes`, so a later check is reached.
    fn reseal(bytes: &mut [u8]) {
        let n = bytes.len() - 8;
        let c = fnv1a64(&bytes[..n]);
        bytes[n..].copy_from_slice(&c.to_le_bytes());
    }

    #[test]
    fn fnv_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn round_trip_and_layout() {
        let bytes = image();
        assert_eq!(bytes.len(), serialized_size(ID, GUID, 16));
        assert_eq!(&bytes[..8], b"FMI2EXPS");
        assert_eq!(&bytes[8..10], &1u16.to_le_bytes());
        assert_eq!(&bytes[12..20], &(bytes.len() as u64).to_le_bytes());
        assert_eq!(&bytes[20..24], &3u32.to_le_bytes());
        assert_eq!(&bytes[24..27], b"Toy");
        let d = deserialize(&bytes, ID, GUID).unwrap();
        assert_eq!(d.layer, layer());
        assert_eq!(d.payload, b"model payload \x00\xff");

        let l = LayerState {
            stop_time: None,
            machine: MachineState::Error,
            ..layer()
        };
        let bytes = serialize(ID, GUID, &l, b"");
        assert_eq!(
            deserialize(&bytes, ID, GUID).unwrap(),
            Decoded {
                layer: l,
                payload: b""
            }
        );
    }

    #[test]
    fn every_single_byte_corruption_is_detected() {
        let good = image();
        for i in 0..good.len() {
            for flip in [0x01u8, 0x80] {
                let mut bad = good.clone();
                bad[i] ^= flip;
                assert!(
                    deserialize(&bad, ID, GUID).is_err(),
                    "flip {flip:#x} at byte {i} not detected"
                );
            }
        }
    }

    #[test]
    fn corruption_of_the_payload_is_a_checksum_error() {
        let mut bad = image();
        let n = bad.len();
        bad[n - 10] ^= 0x20;
        let e = deserialize(&bad, ID, GUID).unwrap_err();
        assert!(e.contains("corrupted") && e.contains("checksum"), "{e}");
    }

    #[test]
    fn truncation_and_extension() {
        let good = image();
        for n in 0..good.len() {
            assert!(
                deserialize(&good[..n], ID, GUID).is_err(),
                "truncated to {n}"
            );
        }
        let e = deserialize(&good[..good.len() - 1], ID, GUID).unwrap_err();
        assert!(e.contains("bytes"), "{e}");
        let mut longer = good.clone();
        longer.push(0);
        assert!(deserialize(&longer, ID, GUID)
            .unwrap_err()
            .contains("says it has"));
        assert!(deserialize(&[], ID, GUID)
            .unwrap_err()
            .contains("too short"));
    }

    #[test]
    fn magic_version_identifier_guid_mismatches() {
        let mut bad = image();
        bad[0] = b'X';
        assert!(deserialize(&bad, ID, GUID).unwrap_err().contains("magic"));

        let mut bad = image();
        bad[8..10].copy_from_slice(&2u16.to_le_bytes());
        reseal(&mut bad);
        let e = deserialize(&bad, ID, GUID).unwrap_err();
        assert!(e.contains("format version 2"), "{e}");

        let e = deserialize(&image(), "Other", GUID).unwrap_err();
        assert!(e.contains("\"Toy\"") && e.contains("\"Other\""), "{e}");

        let other = serialize(ID, "{other-guid}", &layer(), b"x");
        let e = deserialize(&other, ID, GUID).unwrap_err();
        assert!(e.contains("GUID \"{other-guid}\""), "{e}");

        let mut bad = image();
        bad[10] = 1;
        reseal(&mut bad);
        assert!(deserialize(&bad, ID, GUID).unwrap_err().contains("flags"));
    }

    #[test]
    fn invalid_layer_fields() {
        let pos = 20 + 4 + ID.len() + 4 + GUID.len();
        for (offset, value, needle) in [
            (0, 8u8, "machine state code 8"),
            (0, 3, "machine state code 3"),
            (0, 200, "code 200"),
            (1, 2, "stop-time flag 2"),
        ] {
            let mut bad = image();
            bad[pos + offset] = value;
            reseal(&mut bad);
            let e = deserialize(&bad, ID, GUID).unwrap_err();
            assert!(e.contains(needle), "{e}");
        }
        let mut bad = image();
        bad[pos + 2..pos + 10].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
        reseal(&mut bad);
        assert!(deserialize(&bad, ID, GUID)
            .unwrap_err()
            .contains("non-finite"));
    }

    #[test]
    fn huge_lengths_do_not_overflow() {
        let mut bad = image();
        bad[20..24].copy_from_slice(&u32::MAX.to_le_bytes());
        reseal(&mut bad);
        assert!(deserialize(&bad, ID, GUID)
            .unwrap_err()
            .contains("truncated"));
        let mut bad = image();
        let p = bad.len() - 8 - 16 - 8;
        bad[p..p + 8].copy_from_slice(&u64::MAX.to_le_bytes());
        reseal(&mut bad);
        assert!(deserialize(&bad, ID, GUID).is_err());
    }

    #[test]
    fn state_pointer_checks() {
        static A: std::sync::OnceLock<ModelInterface> = std::sync::OnceLock::new();
        static B: std::sync::OnceLock<ModelInterface> = std::sync::OnceLock::new();
        let mk = || ModelInterface {
            model_identifier: "m".into(),
            description: String::new(),
            variables: vec![],
            units: vec![],
            default_start_time: 0.0,
            default_stop_time: 1.0,
            default_step_size: 0.1,
        };
        let a = A.get_or_init(mk);
        let b = B.get_or_init(mk);
        let p = FmuState::new(a, LayerState::instantiated(), 7u32).into_raw();
        unsafe {
            assert!(FmuState::<u32>::from_raw(std::ptr::null_mut(), a).is_none());
            assert!(
                FmuState::<u32>::from_raw(p, b).is_none(),
                "state of another model type"
            );
            let s = FmuState::<u32>::from_raw(p, a).unwrap();
            assert_eq!(s.model, 7);
            FmuState::<u32>::free_raw(p);
        }
    }
}
