//! What names and identifies a job: its name (which names its output directory) and the
//! fingerprint of its normalised JSON.

/// 64-bit FNV-1a.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The fingerprint of a normalised job's JSON: [`fnv1a64`] as 16 hex digits, equal for equal
/// jobs. It identifies a job; it is not a cryptographic hash.
pub fn fingerprint(json: &str) -> String {
    format!("{:016x}", fnv1a64(json.as_bytes()))
}

/// Whether `name` can name a job (and its output directory `results/<name>/`).
pub fn validate_name(name: &str) -> Result<(), String> {
    let ok = !name.is_empty()
        && name.len() <= 200
        && !name.starts_with('.')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "{name:?} is not a usable job name: use letters, digits, '-', '_' and '.', not starting with '.' (it names the output directory results/<name>/)"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_of_known_strings() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fingerprint("foobar"), "85944171f73967e8");
    }

    #[test]
    fn names_that_cannot_name_a_directory_are_refused() {
        assert!(validate_name("fig4-a_b.1").is_ok());
        for bad in ["", ".hidden", "a/b", "../x", "é"] {
            assert!(validate_name(bad).is_err(), "{bad:?}");
        }
    }
}
