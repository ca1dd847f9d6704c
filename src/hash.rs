//! Hashes as types. A track's content, an airframe's content and a run's trajectory each get a
//! 64-bit FNV-1a hash; wrapping each in its own type means a track hash can never be compared
//! with a trajectory hash, and every file writes them the same way: 16 lower-case hex digits.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// A string is not 16 hex digits.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a hash (16 hex digits)")]
pub struct BadHash(pub String);

macro_rules! hash_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
        pub struct $name(pub u64);

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{:016x}", self.0)
            }
        }

        impl FromStr for $name {
            type Err = BadHash;
            fn from_str(s: &str) -> Result<Self, BadHash> {
                if s.len() != 16 {
                    return Err(BadHash(s.to_owned()));
                }
                u64::from_str_radix(s, 16)
                    .map($name)
                    .map_err(|_| BadHash(s.to_owned()))
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let s = String::deserialize(d)?;
                s.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}

/// The 64-bit FNV-1a hash of `value`'s RON text (of the empty text when RON cannot write it):
/// the content hashes of tracks and airframes.
pub fn of_ron<T: Serialize + ?Sized>(value: &T) -> u64 {
    crate::rng::fnv1a64(ron::to_string(value).unwrap_or_default().as_bytes())
}

hash_type!(
    /// Hash of a track's content (its RON text as parsed): a replay is flown only on the track
    /// it was recorded on.
    TrackHash
);
hash_type!(
    /// Hash of an airframe's content: a replay flown on another airframe would not be the same
    /// flight, and says so.
    AirframeHash
);
hash_type!(
    /// Hash of every step's state of a run: equal for bit-identical trajectories.
    TrajectoryHash
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hashes_round_trip_as_sixteen_hex_digits() {
        let h = TrackHash(0x00ab_cdef_0123_4567);
        assert_eq!(h.to_string(), "00abcdef01234567");
        assert_eq!("00abcdef01234567".parse::<TrackHash>(), Ok(h));
        let json = serde_json::to_string(&h).unwrap();
        assert_eq!(json, "\"00abcdef01234567\"");
        assert_eq!(serde_json::from_str::<TrackHash>(&json).unwrap(), h);
        assert!("abc".parse::<TrackHash>().is_err());
        assert!("zzzzzzzzzzzzzzzz".parse::<TrajectoryHash>().is_err());
        assert!(serde_json::from_str::<AirframeHash>("\"\"").is_err());
    }
}
