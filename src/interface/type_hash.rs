//! ROS 2 type hashes (`RIHS01_<sha256>`, REP 2011 / REP 2016): the SHA-256 of a type's
//! description in the JSON form `rosidl_generator_type_description` hashes (fields without
//! default values, referenced types sorted by name, `", "` and `": "` separators). Iron and
//! later put them in bag metadata (`type_description_hash`), MCAP channel metadata
//! (`topic_type_hash`) and every endpoint's USER_DATA.

use super::type_description::{Element, Field, MessageType, Primitive, Shape, TypeDescription};
use sha2::{Digest, Sha256};

/// `type_description_interfaces/msg/FieldType` ids of the element types.
fn element_type_id(e: &Element) -> u8 {
    use Primitive::*;
    match e {
        Element::Nested(_) => 1,
        Element::Primitive(p) => match p {
            Int8 => 2,
            // rosidl maps `.msg`'s `char` to IDL `uint8`.
            Uint8 | Char => 3,
            Int16 => 4,
            Uint16 => 5,
            Int32 => 6,
            Uint32 => 7,
            Int64 => 8,
            Uint64 => 9,
            Float32 => 10,
            Float64 => 11,
            Bool => 15,
            Byte => 16,
        },
        Element::String(None) => 17,
        Element::WString(None) => 18,
        Element::String(Some(_)) => 21,
        Element::WString(Some(_)) => 22,
    }
}

/// `(type_id, capacity)`: arrays, bounded and unbounded sequences add 48, 96 and 144.
fn type_id_and_capacity(f: &Field) -> (u16, u64) {
    let base = u16::from(element_type_id(&f.element));
    match f.shape {
        Shape::Single => (base, 0),
        Shape::Array(n) => (base + 48, n),
        Shape::BoundedSequence(n) => (base + 96, n),
        Shape::Sequence => (base + 144, 0),
    }
}

fn field_json(f: &Field) -> String {
    let (type_id, capacity) = type_id_and_capacity(f);
    let string_capacity = match f.element {
        Element::String(Some(n)) | Element::WString(Some(n)) => n,
        _ => 0,
    };
    let nested = match &f.element {
        Element::Nested(name) => name.as_str(),
        _ => "",
    };
    format!(
        "{{\"name\": \"{}\", \"type\": {{\"type_id\": {type_id}, \"capacity\": {capacity}, \"string_capacity\": {string_capacity}, \"nested_type_name\": \"{nested}\"}}}}",
        f.name
    )
}

fn type_json(t: &MessageType) -> String {
    let fields: Vec<String> = t.fields.iter().map(field_json).collect();
    format!("{{\"type_name\": \"{}\", \"fields\": [{}]}}", t.name, fields.join(", "))
}

/// The JSON text that is hashed.
pub fn hashable_json(d: &TypeDescription) -> String {
    // `referenced` is a BTreeMap: sorted by type name, as rosidl sorts them.
    let referenced: Vec<String> = d.referenced.values().map(type_json).collect();
    format!(
        "{{\"type_description\": {}, \"referenced_type_descriptions\": [{}]}}",
        type_json(&d.main),
        referenced.join(", ")
    )
}

/// `RIHS01_` and the lower-case hex SHA-256 of [`hashable_json`].
pub fn rihs01(d: &TypeDescription) -> String {
    let digest = Sha256::digest(hashable_json(d).as_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("RIHS01_{hex}")
}

/// The RIHS01 hash of `ros_type` from its full `ros2msg` schema.
pub fn rihs01_of(ros_type: &str, schema: &str) -> Result<String, super::type_description::SchemaError> {
    TypeDescription::from_schema(ros_type, schema).map(|d| rihs01(&d))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hashes ROS 2 publishes for standard types (as `ros2 topic info -v` and Jazzy's bags
    /// show them; rosbags' `hash_rihs01` gives the same).
    #[test]
    fn standard_types_hash_as_ros_2_publishes() {
        let time = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
        let sep = "================================================================================\n";
        assert_eq!(
            rihs01_of("std_msgs/msg/String", "string data\n").unwrap(),
            "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
        );
        assert_eq!(
            rihs01_of("builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n").unwrap(),
            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"
        );
        assert_eq!(
            rihs01_of("std_msgs/msg/Header", &format!("builtin_interfaces/Time stamp\nstring frame_id\n{sep}{time}"))
                .unwrap(),
            "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"
        );
    }

    #[test]
    fn shapes_and_bounds_have_their_type_ids() {
        let d = TypeDescription::from_schema("p/msg/A", "uint8[4] a\nstring<=5[] b\nbool[<=3] c\nchar d\n").unwrap();
        let json = hashable_json(&d);
        assert!(json.contains("\"name\": \"a\", \"type\": {\"type_id\": 51, \"capacity\": 4,"), "{json}");
        assert!(
            json.contains("\"name\": \"b\", \"type\": {\"type_id\": 165, \"capacity\": 0, \"string_capacity\": 5,"),
            "{json}"
        );
        assert!(json.contains("\"name\": \"c\", \"type\": {\"type_id\": 111, \"capacity\": 3,"), "{json}");
        assert!(json.contains("\"name\": \"d\", \"type\": {\"type_id\": 3,"), "{json}");
    }
}
