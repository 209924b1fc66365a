//! Scenario links: the whole scenario in a URL fragment, versioned — `s1.`
//! followed by the base64url (no padding) of the compact scenario JSON. A
//! malformed or unknown-version fragment is refused with a message that says
//! what was wrong.
//!
//! Deflating the JSON would make links about 40 % shorter, but the
//! compressor costs the browser build more than the wasm size budget allows;
//! a later version (`s2.`) can add it, and this reader will name the version.

use crate::base::error::ScenarioError;
use crate::scenario::Scenario;
use base64::Engine as _;
use base64::engine::general_purpose::URL_SAFE_NO_PAD;

/// The version tag this build writes and reads.
pub const FRAGMENT_VERSION: &str = "s1";
/// Largest decompressed scenario accepted from a link, bytes.
pub const MAX_SCENARIO_BYTES: usize = 4 << 20;

/// Why a fragment was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShareError {
    /// Not a scenario link at all.
    #[error("the link has no scenario (expected #{FRAGMENT_VERSION}.…)")]
    Missing,
    /// A version this build does not read.
    #[error("the link's scenario format {found:?} is not supported; this version of CLPT Lab reads {FRAGMENT_VERSION}")]
    Version {
        /// The version tag found.
        found: String,
    },
    /// The payload is not valid base64url or deflate data.
    #[error("the link's scenario is damaged ({0}); was it cut short when copied?")]
    Encoding(String),
    /// The payload decodes to JSON that is not a valid scenario.
    #[error("the link's scenario is invalid: {0}")]
    Scenario(#[from] ScenarioError),
}

/// The fragment (without `#`) that encodes `scenario`.
pub fn fragment_from_scenario(scenario: &Scenario) -> String {
    let json = serde_json::to_vec(scenario).unwrap_or_default();
    format!("{FRAGMENT_VERSION}.{}", URL_SAFE_NO_PAD.encode(json))
}

/// The scenario of a fragment (with or without the leading `#`).
pub fn scenario_from_fragment(fragment: &str) -> Result<Scenario, ShareError> {
    let f = fragment.trim().trim_start_matches('#');
    // Other fragment uses (such as `#dev`) carry no scenario.
    let Some((version, payload)) = f.split_once('.') else {
        return Err(ShareError::Missing);
    };
    if version != FRAGMENT_VERSION {
        return Err(
            if version.starts_with('s') && version[1..].chars().all(|c| c.is_ascii_digit()) && version.len() > 1 {
                ShareError::Version {
                    found: version.to_string(),
                }
            } else {
                ShareError::Missing
            },
        );
    }
    if payload.len() > MAX_SCENARIO_BYTES / 3 * 4 {
        return Err(ShareError::Encoding(format!("longer than {MAX_SCENARIO_BYTES} bytes")));
    }
    let json = URL_SAFE_NO_PAD
        .decode(payload)
        .map_err(|e| ShareError::Encoding(format!("base64: {e}")))?;
    let text = String::from_utf8(json).map_err(|_| ShareError::Encoding("not UTF-8".into()))?;
    Ok(Scenario::from_json(&text)?)
}
