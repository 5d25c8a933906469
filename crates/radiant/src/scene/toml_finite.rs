//! Non-finite numbers in TOML files (`inf`, `nan`, which TOML allows) are
//! refused at parse time, naming the key and its line, rather than being
//! turned into NaN coordinates or infinite temperatures further on.

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// The first float in `text` that is `inf` or `nan`: its byte offset, its
/// key (`shape.corner`, array positions left out) and its text. `None`
/// when there is none, or when the text does not parse (the caller's
/// parser then reports the syntax error).
pub(crate) fn first_non_finite(text: &str) -> Option<(usize, String, String)> {
    let table = DeTable::parse(text).ok()?;
    find_in_table(table.get_ref(), "")
}

fn find_in_table(table: &DeTable, prefix: &str) -> Option<(usize, String, String)> {
    table.iter().find_map(|(key, value)| {
        let key =
            if prefix.is_empty() { key.get_ref().to_string() } else { format!("{prefix}.{}", key.get_ref()) };
        find_in_value(value, &key)
    })
}

fn find_in_value(value: &Spanned<DeValue>, key: &str) -> Option<(usize, String, String)> {
    match value.get_ref() {
        DeValue::Float(f) if f.as_str().contains("inf") || f.as_str().contains("nan") => {
            Some((value.span().start, key.to_string(), f.as_str().to_string()))
        }
        DeValue::Array(items) => items.into_iter().find_map(|v| find_in_value(v, key)),
        DeValue::Table(table) => find_in_table(table, key),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_inf_and_nan_with_their_keys() {
        let text = "a = 1.0\n[[shape]]\ncorner = [1, -inf, 0]\n";
        let (at, key, value) = first_non_finite(text).unwrap();
        assert_eq!((key.as_str(), value.as_str()), ("shape.corner", "-inf"));
        assert_eq!(text[..at].lines().count(), 3);
        assert_eq!(first_non_finite("t = { x = nan }").map(|f| f.1), Some("t.x".into()));
        assert_eq!(first_non_finite("x = [1e308, 2.5]\ns = \"inf\""), None);
        assert_eq!(first_non_finite("x = = 1"), None);
    }
}
