//! MAVLink 2 message signing: a 32-byte secret key shared with the vehicle, every outgoing frame
//! signed (SHA-256 over the key and the frame, with a timestamp against replays), inbound
//! signatures checked, and unsigned frames flagged (and dropped when signing is required).
//! The signature arithmetic is the `mavlink` crate's; this module owns the key file and the
//! policy.
//!
//! Provisioning: the vehicle must hold the same key. With MAVProxy, `signing setup KEY` on a
//! link to the vehicle sends SETUP_SIGNING over a trusted (USB) connection once; ArduPilot
//! stores the key and from then on accepts signed frames from any link, and unsigned ones only
//! on links where it is not enforced. Keep the key file private (mode 600).

use std::path::Path;

use mavlink::MAVLinkV2MessageRaw;
use mavlink::{SigningConfig, SigningData};

/// How the session signs and checks.
#[derive(Clone, Debug)]
pub struct Signing {
    pub key: [u8; 32],
    /// This ground station's link id in signatures.
    pub link_id: u8,
    /// Drop unsigned frames from the vehicle (always counted).
    pub require_signed: bool,
}

impl Signing {
    pub fn data(&self) -> SigningData {
        SigningData::from_config(SigningConfig::new(
            self.key,
            self.link_id,
            true,
            !self.require_signed,
        ))
    }
}

/// Read a key file: 32 raw bytes, or 64 hexadecimal digits (whitespace ignored).
pub fn load_key(path: &Path) -> Result<[u8; 32], String> {
    let bytes = std::fs::read(path)
        .map_err(|e| format!("{}: cannot read the signing key: {e}", path.display()))?;
    if bytes.len() == 32 {
        return Ok(bytes.try_into().expect("32 bytes"));
    }
    let text: String = String::from_utf8_lossy(&bytes)
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    if text.len() != 64 || !text.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(format!(
            "{}: a signing key is 32 bytes, or 64 hexadecimal digits; this file has {} bytes",
            path.display(),
            bytes.len()
        ));
    }
    let mut key = [0u8; 32];
    for (i, k) in key.iter_mut().enumerate() {
        *k = u8::from_str_radix(&text[2 * i..2 * i + 2], 16).expect("hex digits");
    }
    Ok(key)
}

/// A MAVLink 2 frame's bytes as the crate's raw message (for signing and checking).
pub fn raw_of(bytes: &[u8]) -> MAVLinkV2MessageRaw {
    let mut raw = MAVLinkV2MessageRaw::new();
    let n = bytes.len().min(raw.as_mut_slice().len());
    raw.as_mut_slice()[..n].copy_from_slice(&bytes[..n]);
    raw
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::MavHeader;
    use mavlink::dialects::ardupilotmega::{ATTITUDE_DATA, MavMessage};

    #[test]
    fn a_signed_frame_verifies_and_a_tampered_one_does_not() {
        let signing = Signing {
            key: [7u8; 32],
            link_id: 1,
            require_signed: true,
        };
        let data = signing.data();
        let mut raw = MAVLinkV2MessageRaw::new();
        let msg = MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: 1,
            roll: 0.1,
            pitch: 0.2,
            yaw: 0.3,
            rollspeed: 0.0,
            pitchspeed: 0.0,
            yawspeed: 0.0,
        });
        raw.serialize_message_for_signing(MavHeader::default(), &msg);
        data.sign_message(&mut raw);
        let bytes = raw.raw_bytes().to_vec();
        let checker = Signing { ..signing.clone() }.data();
        assert!(checker.verify_signature(&raw_of(&bytes)));
        let mut tampered = bytes.clone();
        let last = tampered.len() - 1;
        tampered[last] ^= 1;
        assert!(!signing.data().verify_signature(&raw_of(&tampered)));
    }
}
