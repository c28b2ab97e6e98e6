//! The datagram format of the real-time loop (specified in the [module documentation](super)):
//! encoding, decoding with validation, and the CRC-32 that detects corruption.

use std::fmt;

/// The four bytes every datagram starts with.
pub const MAGIC: [u8; 4] = *b"ODSM";
/// Protocol version.
pub const VERSION: u8 = 1;
/// Bytes before the values.
pub const HEADER_LEN: usize = 36;
/// Bytes of the CRC trailer.
pub const TRAILER_LEN: usize = 4;
/// Largest number of values in one datagram.
pub const MAX_VALUES: usize = 64;
/// Largest datagram.
pub const MAX_DATAGRAM: usize = HEADER_LEN + 8 * MAX_VALUES + TRAILER_LEN;

/// Actuation flag: the value repeats the last command because the measurement was missing.
pub const FLAG_HELD: u16 = 1;
/// Actuation flag: the value is the controller's safe output.
pub const FLAG_SAFE: u16 = 2;
/// Actuation flag: the control law saturated.
pub const FLAG_SATURATED: u16 = 4;

/// What a datagram carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Controller → plant: start request; values `[sample_time, n_y, n_u]`.
    Hello = 1,
    /// Plant → controller: the sampled outputs `y_p(k)`; `seq` = sample index `k`.
    Measurement = 2,
    /// Controller → plant: the input `u(k)`; `echo` = the sample index it answers.
    Actuation = 3,
    /// Either way: the experiment is over; no values.
    Bye = 4,
}

impl Kind {
    fn from_u8(b: u8) -> Option<Self> {
        match b {
            1 => Some(Self::Hello),
            2 => Some(Self::Measurement),
            3 => Some(Self::Actuation),
            4 => Some(Self::Bye),
            _ => None,
        }
    }
}

/// One decoded datagram.
#[derive(Debug, Clone, PartialEq)]
pub struct Datagram {
    /// Kind.
    pub kind: Kind,
    /// Flags (`FLAG_*`, actuation only; 0 otherwise).
    pub flags: u16,
    /// Sequence number (the sample index for measurements and actuations).
    pub seq: u64,
    /// Sender timestamp: nanoseconds of the sender's experiment clock (for a measurement, the
    /// model time of the sample, `k·τ`).
    pub time_ns: u64,
    /// For an actuation, the measurement sequence number answered; 0 otherwise.
    pub echo: u64,
    /// Payload values (IEEE-754 binary64, little-endian on the wire).
    pub values: Vec<f64>,
}

/// Why a datagram was rejected (counted as malformed and dropped).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecodeError {
    /// Shorter than header + trailer.
    TooShort(usize),
    /// The first four bytes are not `ODSM`.
    BadMagic,
    /// Unknown protocol version.
    BadVersion(u8),
    /// Unknown kind byte.
    BadKind(u8),
    /// The length does not match the value count (or the count exceeds [`MAX_VALUES`]).
    BadLength {
        /// Bytes received.
        len: usize,
        /// Value count in the header.
        count: usize,
    },
    /// The CRC-32 does not match (corrupted in transit).
    BadCrc,
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::TooShort(n) => {
                write!(f, "datagram of {n} bytes is shorter than the {} of header and CRC", HEADER_LEN + TRAILER_LEN)
            }
            Self::BadMagic => f.write_str("datagram does not start with \"ODSM\""),
            Self::BadVersion(v) => write!(f, "protocol version {v} (expected {VERSION})"),
            Self::BadKind(k) => write!(f, "unknown datagram kind {k}"),
            Self::BadLength { len, count } => {
                write!(f, "datagram of {len} bytes does not hold {count} values (or more than {MAX_VALUES})")
            }
            Self::BadCrc => f.write_str("CRC-32 mismatch (corrupted datagram)"),
        }
    }
}

impl std::error::Error for DecodeError {}

/// CRC-32 (IEEE 802.3: reflected polynomial `0xEDB88320`, initial value and final XOR
/// `0xFFFFFFFF`), bit by bit; `crc32(b"123456789") = 0xCBF43926` (the standard check value).
pub fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

impl Datagram {
    /// A datagram of `kind` with the given fields.
    pub fn new(kind: Kind, seq: u64, time_ns: u64, echo: u64, flags: u16, values: Vec<f64>) -> Self {
        Self { kind, flags, seq, time_ns, echo, values }
    }

    /// The wire bytes. Values beyond [`MAX_VALUES`] are not representable; callers never build
    /// such datagrams (the loop checks the controller's dimensions first), and the excess is cut.
    pub fn encode(&self) -> Vec<u8> {
        let n = self.values.len().min(MAX_VALUES);
        let mut b = Vec::with_capacity(HEADER_LEN + 8 * n + TRAILER_LEN);
        b.extend_from_slice(&MAGIC);
        b.push(VERSION);
        b.push(self.kind as u8);
        b.extend_from_slice(&self.flags.to_le_bytes());
        b.extend_from_slice(&(n as u16).to_le_bytes());
        b.extend_from_slice(&0u16.to_le_bytes());
        b.extend_from_slice(&self.seq.to_le_bytes());
        b.extend_from_slice(&self.time_ns.to_le_bytes());
        b.extend_from_slice(&self.echo.to_le_bytes());
        for v in &self.values[..n] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let crc = crc32(&b);
        b.extend_from_slice(&crc.to_le_bytes());
        b
    }

    /// Parses and validates wire bytes.
    ///
    /// # Errors
    /// [`DecodeError`] for a short, foreign, unknown, mis-sized or corrupted datagram.
    pub fn decode(b: &[u8]) -> Result<Self, DecodeError> {
        if b.len() < HEADER_LEN + TRAILER_LEN {
            return Err(DecodeError::TooShort(b.len()));
        }
        if b[0..4] != MAGIC {
            return Err(DecodeError::BadMagic);
        }
        let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
        let u64_at = |i: usize| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[i..i + 8]);
            u64::from_le_bytes(a)
        };
        let count = usize::from(u16_at(8));
        if count > MAX_VALUES || b.len() != HEADER_LEN + 8 * count + TRAILER_LEN {
            return Err(DecodeError::BadLength { len: b.len(), count });
        }
        let body = b.len() - TRAILER_LEN;
        let crc = u32::from_le_bytes([b[body], b[body + 1], b[body + 2], b[body + 3]]);
        if crc32(&b[..body]) != crc {
            return Err(DecodeError::BadCrc);
        }
        if b[4] != VERSION {
            return Err(DecodeError::BadVersion(b[4]));
        }
        let kind = Kind::from_u8(b[5]).ok_or(DecodeError::BadKind(b[5]))?;
        let values = (0..count)
            .map(|i| f64::from_le_bytes(b[HEADER_LEN + 8 * i..HEADER_LEN + 8 * i + 8].try_into().unwrap_or([0; 8])))
            .collect();
        Ok(Self { kind, flags: u16_at(6), seq: u64_at(12), time_ns: u64_at(20), echo: u64_at(28), values })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn round_trip_and_every_single_byte_corruption_is_detected() {
        let d = Datagram::new(Kind::Actuation, 41, 1_230_000_000, 40, FLAG_HELD, vec![0.25, -1e-300, f64::NAN]);
        let b = d.encode();
        assert_eq!(b.len(), HEADER_LEN + 24 + TRAILER_LEN);
        let e = Datagram::decode(&b).unwrap();
        assert_eq!((e.kind, e.flags, e.seq, e.time_ns, e.echo), (Kind::Actuation, FLAG_HELD, 41, 1_230_000_000, 40));
        assert_eq!(e.values[..2], [0.25, -1e-300]);
        assert!(e.values[2].is_nan());
        // A CRC-32 detects every single-bit error and every burst up to 32 bits; flip each byte.
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x5A;
            assert!(Datagram::decode(&c).is_err(), "byte {i}");
        }
        assert_eq!(Datagram::decode(&b[..10]), Err(DecodeError::TooShort(10)));
        assert_eq!(Datagram::decode(&b[..b.len() - 8]), Err(DecodeError::BadLength { len: b.len() - 8, count: 3 }));
        let mut wrong = b.clone();
        wrong[0] = b'X';
        assert_eq!(Datagram::decode(&wrong), Err(DecodeError::BadMagic));
    }
}
