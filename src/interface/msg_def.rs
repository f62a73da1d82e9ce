//! A minimal `.msg` parser: fields (type, name) and constants, comments dropped.

/// One field or constant of a message definition.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MsgField {
    /// Type as written, e.g. `uint16[]`, `float64[4]`, `builtin_interfaces/Time`.
    pub ty: String,
    /// Field name.
    pub name: String,
}

/// A parsed `.msg` text.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MsgDefinition {
    /// Fields in order.
    pub fields: Vec<MsgField>,
    /// Constants (`TYPE NAME=VALUE`), which do not go on the wire.
    pub constants: Vec<(MsgField, String)>,
}

/// Parses `.msg` text; errors name the line.
pub fn parse(text: &str) -> Result<MsgDefinition, String> {
    let mut def = MsgDefinition::default();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut parts = line.splitn(2, char::is_whitespace);
        let (Some(ty), Some(rest)) = (parts.next(), parts.next()) else {
            return Err(format!("line {}: expected `TYPE NAME`: {raw:?}", i + 1));
        };
        let rest = rest.trim();
        if let Some((name, value)) = rest.split_once('=') {
            let field = MsgField { ty: ty.to_string(), name: name.trim().to_string() };
            def.constants.push((field, value.trim().to_string()));
        } else {
            let name = rest.split_whitespace().next().unwrap_or(rest);
            def.fields.push(MsgField { ty: ty.to_string(), name: name.to_string() });
        }
    }
    Ok(def)
}
