//! The structure of a message type and every type it refers to, read from its full `ros2msg`
//! schema (the `.msg` text, then `MSG: pkg/Name` sections, as MCAP carries it). IDL for plain
//! DDS peers ([`super::idl`]) is rendered from it; fields and constants keep `.msg` order.

use super::msg_def;
use std::collections::BTreeMap;
use std::fmt;

/// A primitive `.msg` type (REP 2011's basic types, `byte` and `char` included).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Primitive {
    /// `bool`.
    Bool,
    /// `byte` (an octet).
    Byte,
    /// `char` (an 8-bit unsigned value in ROS 2).
    Char,
    /// `float32`.
    Float32,
    /// `float64`.
    Float64,
    /// `int8`.
    Int8,
    /// `uint8`.
    Uint8,
    /// `int16`.
    Int16,
    /// `uint16`.
    Uint16,
    /// `int32`.
    Int32,
    /// `uint32`.
    Uint32,
    /// `int64`.
    Int64,
    /// `uint64`.
    Uint64,
}

impl Primitive {
    fn parse(name: &str) -> Option<Self> {
        use Primitive::*;
        Some(match name {
            "bool" => Bool,
            "byte" => Byte,
            "char" => Char,
            "float32" => Float32,
            "float64" => Float64,
            "int8" => Int8,
            "uint8" => Uint8,
            "int16" => Int16,
            "uint16" => Uint16,
            "int32" => Int32,
            "uint32" => Uint32,
            "int64" => Int64,
            "uint64" => Uint64,
            _ => return None,
        })
    }
}

/// What one element of a field is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Element {
    /// A primitive.
    Primitive(Primitive),
    /// `string` or `string<=N`.
    String(Option<u64>),
    /// `wstring` or `wstring<=N`.
    WString(Option<u64>),
    /// Another message, by its full name (`pkg/msg/Name`).
    Nested(String),
}

/// How many elements a field holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// One.
    Single,
    /// `T[N]`.
    Array(u64),
    /// `T[<=N]`.
    BoundedSequence(u64),
    /// `T[]`.
    Sequence,
}

/// One field of a message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    /// Name.
    pub name: String,
    /// Element type.
    pub element: Element,
    /// Count.
    pub shape: Shape,
}

/// A message type: its full name (`pkg/msg/Name`) and fields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MessageType {
    /// `pkg/msg/Name`.
    pub name: String,
    /// Fields in `.msg` order.
    pub fields: Vec<Field>,
}

impl MessageType {
    /// `(package, name)` of `pkg/msg/Name`.
    pub fn parts(&self) -> (&str, &str) {
        split_name(&self.name)
    }
}

fn split_name(full: &str) -> (&str, &str) {
    let package = full.split('/').next().unwrap_or(full);
    let name = full.rsplit('/').next().unwrap_or(full);
    (package, name)
}

/// A type with every type it refers to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TypeDescription {
    /// The type itself.
    pub main: MessageType,
    /// Every type it refers to, directly or not, by full name.
    pub referenced: BTreeMap<String, MessageType>,
}

/// A schema that is not a well-formed `ros2msg` text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SchemaError {
    /// The type whose schema it is.
    pub ty: String,
    /// What is wrong.
    pub why: String,
}

impl fmt::Display for SchemaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "schema of {}: {}", self.ty, self.why)
    }
}

impl std::error::Error for SchemaError {}

const SEPARATOR_CHAR: char = '=';

impl TypeDescription {
    /// The description of `ros_type` (`pkg/msg/Name`) from its full `ros2msg` `schema`.
    pub fn from_schema(ros_type: &str, schema: &str) -> Result<Self, SchemaError> {
        let err = |why: String| SchemaError { ty: ros_type.to_string(), why };
        let mut sections = vec![(ros_type.to_string(), String::new())];
        for line in schema.lines() {
            if !line.is_empty() && line.chars().all(|c| c == SEPARATOR_CHAR) {
                sections.push((String::new(), String::new()));
            } else if let Some(name) = line.strip_prefix("MSG: ") {
                let last = sections.last_mut().ok_or_else(|| err("no section".into()))?;
                last.0 = full_name(name.trim());
            } else if let Some(last) = sections.last_mut() {
                last.1.push_str(line);
                last.1.push('\n');
            }
        }
        let mut types = Vec::new();
        for (name, text) in sections {
            if name.is_empty() {
                return Err(err("a section after a separator has no `MSG: pkg/Name` line".into()));
            }
            types.push(message_type(&name, &text).map_err(err)?);
        }
        let main = types.remove(0);
        let referenced: BTreeMap<String, MessageType> = types.into_iter().map(|t| (t.name.clone(), t)).collect();
        let description = Self { main, referenced };
        description.check_closed().map_err(err)?;
        Ok(description)
    }

    /// Every type, dependencies before the types that use them (the order IDL needs).
    pub fn in_dependency_order(&self) -> Vec<&MessageType> {
        let mut order = Vec::new();
        self.visit(&self.main, &mut order);
        order
    }

    fn visit<'a>(&'a self, ty: &'a MessageType, order: &mut Vec<&'a MessageType>) {
        if order.iter().any(|t| t.name == ty.name) {
            return;
        }
        for field in &ty.fields {
            if let Element::Nested(name) = &field.element {
                if let Some(nested) = self.referenced.get(name) {
                    self.visit(nested, order);
                }
            }
        }
        order.push(ty);
    }

    fn check_closed(&self) -> Result<(), String> {
        for ty in std::iter::once(&self.main).chain(self.referenced.values()) {
            for field in &ty.fields {
                if let Element::Nested(name) = &field.element {
                    if !self.referenced.contains_key(name) {
                        return Err(format!(
                            "{}.{} refers to {name}, which has no `MSG:` section",
                            ty.name, field.name
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// `pkg/Name` or `pkg/msg/Name` as `pkg/msg/Name`.
fn full_name(name: &str) -> String {
    match name.split('/').collect::<Vec<_>>()[..] {
        [package, type_name] => format!("{package}/msg/{type_name}"),
        _ => name.to_string(),
    }
}

fn message_type(name: &str, text: &str) -> Result<MessageType, String> {
    let def = msg_def::parse(text).map_err(|e| format!("{name}: {e}"))?;
    let (package, _) = split_name(name);
    let fields = def.fields.iter().map(|f| field(package, &f.ty, &f.name)).collect::<Result<_, _>>()?;
    Ok(MessageType { name: name.to_string(), fields })
}

fn field(package: &str, ty: &str, name: &str) -> Result<Field, String> {
    let bad = |why: &str| format!("field `{ty} {name}`: {why}");
    let number = |s: &str| s.parse::<u64>().map_err(|_| bad("the array or string bound is not a number"));
    let (base, shape) = match ty.split_once('[') {
        None => (ty, Shape::Single),
        Some((base, rest)) => {
            let inner = rest.strip_suffix(']').ok_or_else(|| bad("`[` without `]`"))?;
            let shape = match inner.strip_prefix("<=") {
                _ if inner.is_empty() => Shape::Sequence,
                Some(bound) => Shape::BoundedSequence(number(bound)?),
                None => Shape::Array(number(inner)?),
            };
            (base, shape)
        }
    };
    let element = if let Some(p) = Primitive::parse(base) {
        Element::Primitive(p)
    } else if let Some(bound) = base.strip_prefix("string") {
        Element::String(string_bound(bound).map_err(|w| bad(&w))?)
    } else if let Some(bound) = base.strip_prefix("wstring") {
        Element::WString(string_bound(bound).map_err(|w| bad(&w))?)
    } else if base.contains('/') {
        Element::Nested(full_name(base))
    } else if base.chars().next().is_some_and(|c| c.is_ascii_uppercase()) {
        Element::Nested(format!("{package}/msg/{base}"))
    } else {
        return Err(bad("unknown type"));
    };
    Ok(Field { name: name.to_string(), element, shape })
}

fn string_bound(rest: &str) -> Result<Option<u64>, String> {
    match rest {
        "" => Ok(None),
        _ => rest
            .strip_prefix("<=")
            .and_then(|n| n.parse().ok())
            .map(Some)
            .ok_or_else(|| format!("`string{rest}` is not `string` or `string<=N`")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_schema_gives_the_type_and_every_dependency_in_order() {
        let schema = "std_msgs/Header header\nPoint[<=3] p\nstring<=8 s\nfloat64[4] a\n\
            ================================================================================\n\
            MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
            ================================================================================\n\
            MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n\
            ================================================================================\n\
            MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";
        let d = TypeDescription::from_schema("geometry_msgs/msg/Polygonish", schema).unwrap();
        let order: Vec<&str> = d.in_dependency_order().iter().map(|t| t.name.as_str()).collect();
        assert_eq!(
            order,
            [
                "builtin_interfaces/msg/Time",
                "std_msgs/msg/Header",
                "geometry_msgs/msg/Point",
                "geometry_msgs/msg/Polygonish"
            ]
        );
        let f = &d.main.fields;
        assert_eq!(f[1].element, Element::Nested("geometry_msgs/msg/Point".into()));
        assert_eq!(f[1].shape, Shape::BoundedSequence(3));
        assert_eq!(f[2].element, Element::String(Some(8)));
        assert_eq!(f[3].shape, Shape::Array(4));
    }

    #[test]
    fn a_missing_dependency_or_a_bad_type_is_named() {
        let e = TypeDescription::from_schema("a/msg/B", "Missing m\n").unwrap_err();
        assert!(e.to_string().contains("a/msg/B.m refers to a/msg/Missing"), "{e}");
        let e = TypeDescription::from_schema("a/msg/B", "flot64 x\n").unwrap_err();
        assert!(e.to_string().contains("`flot64 x`: unknown type"), "{e}");
        let e = TypeDescription::from_schema("a/msg/B", "int32[x] y\n").unwrap_err();
        assert!(e.to_string().contains("not a number"), "{e}");
    }
}
