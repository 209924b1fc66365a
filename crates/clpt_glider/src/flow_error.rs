//! The flow error a glider measures: each segment's depth-averaged current
//! minus the model's current where and when the current is referred to,
//! `f_k = DAC_k − F_M(lat_uv_k, lon_uv_k, time_uv_k)` — the observations the
//! paper's field comparison fits its bias to. The model is any function of
//! the current's time and place (an ocean-model file's layer, a scenario's
//! `F_M`), so this module needs neither.

use crate::record::Current;
use serde::Serialize;

/// One flow-error sample: the glider's current, the model's, and their difference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlowErrorSample {
    /// When the current is referred to, s since 1970-01-01T00:00:00Z.
    pub t_unix_s: f64,
    /// Where, degrees north.
    pub lat_deg: f64,
    /// Where, degrees east.
    pub lon_deg: f64,
    /// The glider's depth-averaged current, east, m/s.
    pub dac_u_m_s: f64,
    /// The glider's depth-averaged current, north, m/s.
    pub dac_v_m_s: f64,
    /// The model's current there and then, east, m/s.
    pub model_u_m_s: f64,
    /// The model's current there and then, north, m/s.
    pub model_v_m_s: f64,
    /// The flow error `DAC − F_M`, east, m/s.
    pub u_m_s: f64,
    /// The flow error `DAC − F_M`, north, m/s.
    pub v_m_s: f64,
}

/// The flow error at a deployment's currents, and the currents the model had no value for.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct FlowError {
    /// The samples, in the currents' order (by time).
    pub samples: Vec<FlowErrorSample>,
    /// One line per current left out, saying why.
    pub skipped: Vec<String>,
}

/// The flow error of each current against `model`, which gives the model's
/// (east, north) current in m/s at a current's time and place, or why it has none
/// (land, outside the grid or the times).
pub fn flow_error(currents: &[Current], mut model: impl FnMut(&Current) -> Result<(f64, f64), String>) -> FlowError {
    let mut out = FlowError::default();
    for c in currents {
        match model(c) {
            Ok((mu, mv)) if mu.is_finite() && mv.is_finite() => out.samples.push(FlowErrorSample {
                t_unix_s: c.t_unix_s,
                lat_deg: c.lat_deg,
                lon_deg: c.lon_deg,
                dac_u_m_s: c.u_m_s,
                dac_v_m_s: c.v_m_s,
                model_u_m_s: mu,
                model_v_m_s: mv,
                u_m_s: c.u_m_s - mu,
                v_m_s: c.v_m_s - mv,
            }),
            Ok(_) => out.skipped.push(format!(
                "{} ({:.5}° N, {:.5}° E): the model's current is not finite",
                crate::times::iso8601_from_unix(c.t_unix_s),
                c.lat_deg,
                c.lon_deg
            )),
            Err(why) => out.skipped.push(format!(
                "{} ({:.5}° N, {:.5}° E): {why}",
                crate::times::iso8601_from_unix(c.t_unix_s),
                c.lat_deg,
                c.lon_deg
            )),
        }
    }
    out
}

impl FlowError {
    /// The mean flow error (east, north), m/s; `None` without samples.
    pub fn mean_m_s(&self) -> Option<(f64, f64)> {
        let n = self.samples.len() as f64;
        (n > 0.0).then(|| {
            let (u, v) = self
                .samples
                .iter()
                .fold((0.0, 0.0), |(a, b), s| (a + s.u_m_s, b + s.v_m_s));
            (u / n, v / n)
        })
    }

    /// The RMS of `|f|`, m/s; `None` without samples.
    pub fn rms_m_s(&self) -> Option<f64> {
        let n = self.samples.len() as f64;
        (n > 0.0).then(|| {
            (self
                .samples
                .iter()
                .map(|s| s.u_m_s * s.u_m_s + s.v_m_s * s.v_m_s)
                .sum::<f64>()
                / n)
                .sqrt()
        })
    }

    /// The series as the flow-error CSV `t_s,u,v` the harmonic analysis and
    /// the app read, with `t_s` counted from `t0_unix_s` (the run's t = 0).
    pub fn to_csv(&self, t0_unix_s: f64) -> String {
        let mut out = String::from("t_s,u,v\n");
        for s in &self.samples {
            out += &format!("{},{},{}\n", s.t_unix_s - t0_unix_s, s.u_m_s, s.v_m_s);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn current(t: f64, u: f64, v: f64) -> Current {
        Current {
            t_unix_s: t,
            lat_deg: 33.5,
            lon_deg: -78.8,
            u_m_s: u,
            v_m_s: v,
        }
    }

    #[test]
    fn the_error_is_dac_minus_model_and_gaps_are_named() {
        let currents = [
            current(0.0, 0.3, 0.1),
            current(10.0, 0.2, -0.1),
            current(20.0, 0.1, 0.0),
            current(30.0, 0.0, 0.0),
        ];
        let fe = flow_error(&currents, |c| match c.t_unix_s {
            t if t < 15.0 => Ok((0.1 * t, 0.05)),
            t if t < 25.0 => Err("on land".into()),
            _ => Ok((f64::NAN, 0.0)),
        });
        assert_eq!(fe.samples.len(), 2);
        assert_eq!((fe.samples[0].u_m_s, fe.samples[0].v_m_s), (0.3, 0.1 - 0.05));
        assert_eq!((fe.samples[1].u_m_s, fe.samples[1].v_m_s), (0.2 - 1.0, -0.1 - 0.05));
        assert_eq!(fe.skipped.len(), 2);
        assert!(
            fe.skipped[0].starts_with("1970-01-01T00:00:20Z") && fe.skipped[0].ends_with("on land"),
            "{:?}",
            fe.skipped
        );
        assert!(fe.skipped[1].contains("not finite"));
        let (mu, mv) = fe.mean_m_s().unwrap();
        assert!((mu - (0.3 - 0.8) / 2.0).abs() < 1e-15 && (mv - (0.05 - 0.15) / 2.0).abs() < 1e-15);
        let rms = ((0.3f64.powi(2) + 0.05f64.powi(2) + 0.8f64.powi(2) + 0.15f64.powi(2)) / 2.0).sqrt();
        assert!((fe.rms_m_s().unwrap() - rms).abs() < 1e-15);
        assert_eq!(
            fe.to_csv(-5.0),
            format!("t_s,u,v\n5,0.3,{}\n15,{},{}\n", 0.1 - 0.05, 0.2 - 1.0, -0.1 - 0.05)
        );
        assert_eq!(FlowError::default().mean_m_s(), None);
        assert_eq!(FlowError::default().rms_m_s(), None);
    }
}
