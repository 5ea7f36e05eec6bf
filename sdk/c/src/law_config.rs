//! Numbers from the law configuration (`ESAIL_LAW_CONFIG`, a TOML file), so a C law can
//! take its gains and limits from the scenario's `law-config` without a TOML parser of its
//! own: `esail_law_config_number("spin-rate.k-t", &k_t)`.

/// Looks up the dotted `key` (`table.sub.key`) in the TOML file at `path`: `Ok(Some(x))` for
/// a number (an integer is converted), `Ok(None)` when the key is absent, an error naming
/// the file and key when the file does not read or parse, or the value is not a number.
pub fn number(path: &str, key: &str) -> Result<Option<f64>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("reading {path}: {e}"))?;
    let table: toml::Table = text.parse().map_err(|e| format!("{path}: {e}"))?;
    let mut parts = key.split('.');
    let first = parts.next().filter(|p| !p.is_empty());
    let Some(first) = first else {
        return Err(format!("{path}: an empty key"));
    };
    let mut value = match table.get(first) {
        Some(v) => v,
        None => return Ok(None),
    };
    for part in parts {
        value = match value.as_table().and_then(|t| t.get(part)) {
            Some(v) => v,
            None => return Ok(None),
        };
    }
    match value {
        toml::Value::Float(x) => Ok(Some(*x)),
        toml::Value::Integer(i) => Ok(Some(*i as f64)),
        other => Err(format!(
            "{path}: key `{key}`: expected a number, found {}",
            other.type_str()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dotted_keys_find_numbers_and_report_absence_and_bad_values() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("law.toml");
        std::fs::write(
            &path,
            "[spin-rate]\nk-t = 20.5\nk-c = 3\nname = \"x\"\n[limits]\nru-force-n = 0.02\n",
        )
        .unwrap();
        let p = path.to_str().unwrap();
        assert_eq!(number(p, "spin-rate.k-t"), Ok(Some(20.5)));
        assert_eq!(number(p, "spin-rate.k-c"), Ok(Some(3.0)));
        assert_eq!(number(p, "limits.ru-force-n"), Ok(Some(0.02)));
        assert_eq!(number(p, "limits.hub-torque-nm"), Ok(None));
        assert_eq!(number(p, "model.baseline-voltage-v"), Ok(None));
        let e = number(p, "spin-rate.name").unwrap_err();
        assert!(
            e.contains("key `spin-rate.name`: expected a number, found string"),
            "{e}"
        );
        let e = number("/no/such/law.toml", "a").unwrap_err();
        assert!(e.starts_with("reading /no/such/law.toml"), "{e}");
        std::fs::write(&path, "[spin-rate\n").unwrap();
        assert!(number(p, "spin-rate.k-t").unwrap_err().starts_with(p));
    }
}
