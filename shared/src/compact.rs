//! Serde adapters that store large numeric arrays as one little-endian byte string in
//! binary formats (postcard), so a depth image costs exactly 2 or 4 bytes a pixel and
//! decodes with one bounds check; human-readable formats (JSON) get plain number arrays.

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserializer, Serializer};
use std::fmt;
use std::marker::PhantomData;

/// Preallocation cap for sequences whose length comes from untrusted input.
const MAX_PREALLOC: usize = 4096;

/// A fixed-size number that packs into little-endian bytes.
pub(crate) trait Packed: Copy + serde::Serialize + for<'de> serde::Deserialize<'de> {
    const SIZE: usize;
    const NAME: &'static str;
    fn write_le(self, out: &mut Vec<u8>);
    fn read_le(bytes: &[u8]) -> Self;
    /// What a JSON `null` element means, if anything (non-finite floats are written as
    /// `null` by JSON serialisers).
    fn from_null() -> Option<Self> {
        None
    }
}

macro_rules! packed {
    ($t:ty, $name:literal $(, null = $null:expr)?) => {
        impl Packed for $t {
            const SIZE: usize = std::mem::size_of::<$t>();
            const NAME: &'static str = $name;
            fn write_le(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
            fn read_le(bytes: &[u8]) -> Self {
                let mut raw = [0u8; std::mem::size_of::<$t>()];
                raw.copy_from_slice(bytes);
                <$t>::from_le_bytes(raw)
            }
            $(fn from_null() -> Option<Self> {
                Some($null)
            })?
        }
    };
}

packed!(u16, "u16");
packed!(f32, "f32", null = f32::NAN);
packed!(i8, "i8");

pub(crate) fn serialize<T: Packed, S: Serializer>(values: &[T], s: S) -> Result<S::Ok, S::Error> {
    if s.is_human_readable() {
        s.collect_seq(values)
    } else {
        let mut bytes = Vec::with_capacity(values.len() * T::SIZE);
        for v in values {
            v.write_le(&mut bytes);
        }
        s.serialize_bytes(&bytes)
    }
}

pub(crate) fn deserialize<'de, T: Packed, D: Deserializer<'de>>(d: D) -> Result<Vec<T>, D::Error> {
    if d.is_human_readable() {
        d.deserialize_seq(PackedVisitor(PhantomData))
    } else {
        d.deserialize_bytes(PackedVisitor(PhantomData))
    }
}

struct PackedVisitor<T>(PhantomData<T>);

impl<'de, T: Packed> Visitor<'de> for PackedVisitor<T> {
    type Value = Vec<T>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a packed little-endian {} array or a sequence of {}", T::NAME, T::NAME)
    }

    fn visit_bytes<E: de::Error>(self, bytes: &[u8]) -> Result<Vec<T>, E> {
        if !bytes.len().is_multiple_of(T::SIZE) {
            return Err(E::invalid_length(bytes.len(), &self));
        }
        Ok(bytes.chunks_exact(T::SIZE).map(T::read_le).collect())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
        let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(MAX_PREALLOC));
        while let Some(v) = seq.next_element::<Option<T>>()? {
            match v.or_else(T::from_null) {
                Some(v) => values.push(v),
                None => return Err(de::Error::invalid_type(de::Unexpected::Option, &self)),
            }
        }
        Ok(values)
    }
}

/// `#[serde(with = "crate::compact::u16s")]`
pub(crate) mod u16s {
    pub(crate) fn serialize<S: serde::Serializer>(v: &[u16], s: S) -> Result<S::Ok, S::Error> {
        super::serialize(v, s)
    }
    pub(crate) fn deserialize<'de, D: serde::Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<u16>, D::Error> {
        super::deserialize(d)
    }
}

/// `#[serde(with = "crate::compact::f32s")]`
pub(crate) mod f32s {
    pub(crate) fn serialize<S: serde::Serializer>(v: &[f32], s: S) -> Result<S::Ok, S::Error> {
        super::serialize(v, s)
    }
    pub(crate) fn deserialize<'de, D: serde::Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<f32>, D::Error> {
        super::deserialize(d)
    }
}

/// `#[serde(with = "crate::compact::i8s")]`
pub(crate) mod i8s {
    pub(crate) fn serialize<S: serde::Serializer>(v: &[i8], s: S) -> Result<S::Ok, S::Error> {
        super::serialize(v, s)
    }
    pub(crate) fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<i8>, D::Error> {
        super::deserialize(d)
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Arrays {
        #[serde(with = "super::u16s")]
        a: Vec<u16>,
        #[serde(with = "super::f32s")]
        b: Vec<f32>,
        #[serde(with = "super::i8s")]
        c: Vec<i8>,
    }

    #[test]
    fn postcard_layout_is_length_then_little_endian_bytes() {
        let v = Arrays { a: vec![0x0102, 0xfffe], b: vec![1.0], c: vec![-1, 100] };
        let bytes = postcard::to_allocvec(&v).unwrap();
        // varint byte length, then raw little-endian values.
        let expected: Vec<u8> = [4, 0x02, 0x01, 0xfe, 0xff]
            .into_iter()
            .chain([4])
            .chain(1.0f32.to_le_bytes())
            .chain([2, 0xff, 100])
            .collect();
        assert_eq!(bytes, expected);
        assert_eq!(postcard::from_bytes::<Arrays>(&bytes).unwrap(), v);
    }

    #[test]
    fn odd_byte_counts_are_rejected() {
        // a: 3 bytes cannot hold u16 values.
        let bytes = [3u8, 1, 2, 3, 0, 0];
        assert!(postcard::from_bytes::<Arrays>(&bytes).is_err());
    }

    #[test]
    fn json_uses_plain_numbers() {
        let v = Arrays { a: vec![7, 65535], b: vec![0.5], c: vec![-1] };
        let json = serde_json::to_string(&v).unwrap();
        assert_eq!(json, r#"{"a":[7,65535],"b":[0.5],"c":[-1]}"#);
        assert_eq!(serde_json::from_str::<Arrays>(&json).unwrap(), v);
    }

    #[test]
    fn json_null_is_nan_for_floats_only() {
        let v = Arrays { a: vec![], b: vec![f32::INFINITY, 2.0], c: vec![] };
        let json = serde_json::to_string(&v).unwrap();
        assert_eq!(json, r#"{"a":[],"b":[null,2.0],"c":[]}"#);
        let back = serde_json::from_str::<Arrays>(&json).unwrap();
        assert!(back.b[0].is_nan() && back.b[1] == 2.0);
        assert!(serde_json::from_str::<Arrays>(r#"{"a":[null],"b":[],"c":[]}"#).is_err());
    }
}
