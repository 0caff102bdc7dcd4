//! The conventions of icepic's JSON files: a number that is not finite (a run that failed has
//! NaN peaks) is written as `null`, serde_json's rule, and read back as NaN by
//! [`nan_if_null`], so that every file icepic writes reads back.

use serde::{Deserialize, Deserializer};

/// Deserialize an `f64` that may be `null` (written for NaN): `null` reads as NaN.
pub fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Option::<f64>::deserialize(d).map(|x| x.unwrap_or(f64::NAN))
}

/// Deserialize a map of `f64` values that may be `null`: `null` reads as NaN.
pub fn nan_if_null_values<'de, D: Deserializer<'de>, K: Deserialize<'de> + Ord>(
    d: D,
) -> Result<std::collections::BTreeMap<K, f64>, D::Error> {
    let m = std::collections::BTreeMap::<K, Option<f64>>::deserialize(d)?;
    Ok(m.into_iter().map(|(k, v)| (k, v.unwrap_or(f64::NAN))).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Serialize, serde::Deserialize)]
    struct X {
        #[serde(deserialize_with = "nan_if_null")]
        x: f64,
    }

    #[test]
    fn nan_is_written_as_null_and_read_back_as_nan() {
        let text = serde_json::to_string(&X { x: f64::NAN }).unwrap();
        assert_eq!(text, r#"{"x":null}"#);
        assert!(serde_json::from_str::<X>(&text).unwrap().x.is_nan());
        assert_eq!(serde_json::from_str::<X>(r#"{"x":0.5}"#).unwrap().x, 0.5);
    }
}
