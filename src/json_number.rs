//! How the JSON outputs write numbers. JSON has no infinity or NaN, so a non-finite number is
//! written as the string "inf", "-inf" or "nan"; an f32 is widened to f64 first, as results.json
//! has always written it (τ = 0.05 is 0.05000000074505806), except in a sweep's list of τ, which
//! has always been written at the f32's shortest. One module for every output's conventions:
//! `render --json`, results.json, summary.json and temporal.json.

/// A number, or its name when it is not finite.
pub fn finite_or_string<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else if v.is_nan() {
        s.serialize_str("nan")
    } else if *v > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

/// [`finite_or_string`] of an f32, widened (τ: ∞ is "inf").
pub fn f32_finite_or_string<S: serde::Serializer>(v: &f32, s: S) -> Result<S::Ok, S::Error> {
    finite_or_string(&f64::from(*v), s)
}

/// [`finite_or_string`], or null when absent.
pub fn opt_finite_or_string<S: serde::Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => finite_or_string(v, s),
        None => s.serialize_none(),
    }
}

/// A list of f32 at their shortest (a sweep's τ list, `settings.thresholds`: 0.05 stays 0.05),
/// a non-finite one as "inf" (τ is never NaN or −∞: validation refuses them).
pub fn f32s_finite_or_string<S: serde::Serializer>(v: &[f32], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for &x in v {
        if x.is_finite() {
            seq.serialize_element(&x)?;
        } else {
            seq.serialize_element("inf")?;
        }
    }
    seq.end()
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize)]
    struct Row {
        #[serde(serialize_with = "super::f32_finite_or_string")]
        tau: f32,
        #[serde(serialize_with = "super::finite_or_string")]
        x: f64,
        #[serde(serialize_with = "super::opt_finite_or_string")]
        y: Option<f64>,
    }

    #[test]
    fn non_finite_numbers_are_named_and_f32_is_widened() {
        let json = |tau, x, y| serde_json::to_string(&Row { tau, x, y }).unwrap();
        assert_eq!(json(0.05, 1.5, None), r#"{"tau":0.05000000074505806,"x":1.5,"y":null}"#);
        assert_eq!(json(f32::INFINITY, f64::NEG_INFINITY, Some(f64::NAN)), r#"{"tau":"inf","x":"-inf","y":"nan"}"#);
        #[derive(serde::Serialize)]
        struct List(#[serde(serialize_with = "super::f32s_finite_or_string")] Vec<f32>);
        assert_eq!(serde_json::to_string(&List(vec![0.05, f32::INFINITY])).unwrap(), r#"[0.05,"inf"]"#);
    }
}
