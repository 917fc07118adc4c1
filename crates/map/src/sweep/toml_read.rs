//! TOML helpers for the spec: tables in document order, dotted keys flattened, and parse
//! messages that quote (an excerpt of) the offending line.

use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};

/// A TOML table with its keys in the order the file writes them (the `toml` crate's own
/// table sorts them; the order of `[params]` fixes the design numbering and the plot axes).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Ordered(pub Vec<(String, toml::Value)>);

impl<'de> Deserialize<'de> for Ordered {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct OrderedVisitor;
        impl<'de> Visitor<'de> for OrderedVisitor {
            type Value = Ordered;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a table")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Ordered, A::Error> {
                let mut entries = Vec::new();
                while let Some((key, value)) = map.next_entry::<String, toml::Value>()? {
                    entries.push((key, value));
                }
                Ok(Ordered(entries))
            }
        }
        deserializer.deserialize_map(OrderedVisitor)
    }
}

impl Ordered {
    /// Nested tables joined into dotted paths: `cylinder.diameter_mm = ">= 300"` (a table
    /// `cylinder` in TOML) and `"cylinder.diameter_mm" = ">= 300"` both give that path.
    pub fn flattened(&self) -> Vec<(String, toml::Value)> {
        fn walk(prefix: &str, value: &toml::Value, out: &mut Vec<(String, toml::Value)>) {
            match value {
                toml::Value::Table(table) => {
                    for (key, inner) in table {
                        walk(&format!("{prefix}.{key}"), inner, out);
                    }
                }
                other => out.push((prefix.to_string(), other.clone())),
            }
        }
        let mut out = Vec::new();
        for (key, value) in &self.0 {
            walk(key, value, &mut out);
        }
        out
    }
}

/// toml's message with an excerpt of the line it points at (its message alone may not name
/// the key); see [`crate::input::toml_message`].
pub fn message(text: &str, err: &toml::de::Error) -> String {
    crate::input::toml_message(text, err)
}
