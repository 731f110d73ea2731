//! Little-endian encoding of the run state for checkpoints: plain numbers and arrays, in the
//! order the state is written. Reads are bounds-checked: a short or corrupt buffer is an error,
//! never a panic (the file's checksum catches corruption before decoding starts, this catches
//! what a checksum cannot: a file of another version or layout).

use dem::DVec3;

#[derive(Debug, Default)]
pub struct Encoder {
    pub bytes: Vec<u8>,
}

impl Encoder {
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    pub fn u16(&mut self, v: u16) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u128(&mut self, v: u128) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    /// Bit for bit, NaN payloads included.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn vec3(&mut self, v: DVec3) {
        self.f64(v.x);
        self.f64(v.y);
        self.f64(v.z);
    }
    pub fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }
    pub fn blob(&mut self, b: &[u8]) {
        self.len(b.len());
        self.bytes.extend_from_slice(b);
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DecodeError(pub String);

impl std::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

pub struct Decoder<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Decoder<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Decoder { bytes, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len()).ok_or_else(|| {
            DecodeError(format!("the state ends at byte {} where {n} more were expected", self.bytes.len()))
        })?;
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], DecodeError> {
        Ok(self.take(N)?.try_into().expect("take returns N bytes"))
    }
    pub fn u8(&mut self) -> Result<u8, DecodeError> {
        Ok(self.take(1)?[0])
    }
    pub fn u16(&mut self) -> Result<u16, DecodeError> {
        Ok(u16::from_le_bytes(self.array()?))
    }
    pub fn u64(&mut self) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    pub fn u128(&mut self) -> Result<u128, DecodeError> {
        Ok(u128::from_le_bytes(self.array()?))
    }
    pub fn f64(&mut self) -> Result<f64, DecodeError> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn vec3(&mut self) -> Result<DVec3, DecodeError> {
        Ok(DVec3::new(self.f64()?, self.f64()?, self.f64()?))
    }
    /// A length, refused when it could not fit in what is left (`unit` bytes per item), so a
    /// corrupt length never makes a huge allocation.
    pub fn len(&mut self, unit: usize) -> Result<usize, DecodeError> {
        let n = self.u64()?;
        let left = (self.bytes.len() - self.pos) as u64;
        if n.saturating_mul(unit.max(1) as u64) > left {
            return Err(DecodeError(format!("a length of {n} items does not fit in the {left} bytes left")));
        }
        Ok(n as usize)
    }
    pub fn blob(&mut self) -> Result<&'a [u8], DecodeError> {
        let n = self.len(1)?;
        self.take(n)
    }
    pub fn finish(self) -> Result<(), DecodeError> {
        if self.pos == self.bytes.len() {
            Ok(())
        } else {
            Err(DecodeError(format!("{} bytes left over after the state", self.bytes.len() - self.pos)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_bit_for_bit_and_short_input_is_an_error() {
        let mut e = Encoder::default();
        e.u8(7);
        e.u16(65_000);
        e.u64(u64::MAX - 3);
        e.u128(1 << 100);
        e.f64(-0.0);
        e.f64(f64::from_bits(0x7ff8_0000_0000_1234));
        e.vec3(DVec3::new(1.0 / 3.0, -2.5e-300, 7.0));
        e.blob(b"abc");
        let mut d = Decoder::new(&e.bytes);
        assert_eq!(d.u8().unwrap(), 7);
        assert_eq!(d.u16().unwrap(), 65_000);
        assert_eq!(d.u64().unwrap(), u64::MAX - 3);
        assert_eq!(d.u128().unwrap(), 1 << 100);
        assert_eq!(d.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(d.f64().unwrap().to_bits(), 0x7ff8_0000_0000_1234);
        assert_eq!(d.vec3().unwrap(), DVec3::new(1.0 / 3.0, -2.5e-300, 7.0));
        assert_eq!(d.blob().unwrap(), b"abc");
        d.finish().unwrap();

        let mut short = Decoder::new(&e.bytes[..5]);
        short.u8().unwrap();
        assert!(short.u64().is_err());
        let mut huge = Encoder::default();
        huge.u64(u64::MAX);
        assert!(Decoder::new(&huge.bytes).len(8).is_err());
    }
}
