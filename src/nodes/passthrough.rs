//! Republishing recorded messages of a type this package does not know (`replay` of another
//! tool's bag, decision 0014 as amended in issue 11): the recorded CDR bytes go out as they
//! are, under the recorded type name, with the recorded schema's RIHS01 hash in USER_DATA.
//! Nothing is decoded, so nothing can be checked beyond the encapsulation header.

use super::{announce_type_hash, dds_topic_of_type};
use crate::bag::read::ChannelInfo;
use crate::error::NodeError;
use crate::ros_args::RosArgs;
use ros2_client::{MessageTypeName, Node, QosProfile};
use serde::ser::SerializeTuple;

/// The bytes after a CDR encapsulation header, written as they are.
#[derive(Debug)]
pub struct RawCdr(pub Vec<u8>);

impl serde::Serialize for RawCdr {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        // A tuple has no length prefix in CDR: the bytes come out unchanged, and since they
        // start at the payload's first byte, the recorded alignment holds.
        let mut t = s.serialize_tuple(self.0.len())?;
        for b in &self.0 {
            t.serialize_element(b)?;
        }
        t.end()
    }
}

/// Little-endian plain CDR, the encapsulation rmw writes (and the only one RustDDS sends).
const CDR_LE: [u8; 2] = [0x00, 0x01];

/// The payload of a recorded message, or why it cannot be sent as it is.
pub fn payload(data: &[u8]) -> Result<&[u8], String> {
    match data {
        [a, b, _, _, rest @ ..] if [*a, *b] == CDR_LE => Ok(rest),
        [a, b, _, _, ..] => Err(format!("encapsulation {a:02x}{b:02x} is not little-endian CDR (0001)")),
        _ => Err(format!("{} bytes: shorter than a CDR header", data.len())),
    }
}

/// `pkg/msg/Name` as ros2-client names a type; `None` for any other form.
pub fn message_type_name(ros_type: &str) -> Option<MessageTypeName> {
    match ros_type.split('/').collect::<Vec<_>>()[..] {
        [package, "msg", name] if !package.is_empty() && !name.is_empty() => Some(MessageTypeName::new(package, name)),
        _ => None,
    }
}

/// A publisher of `channel`'s recorded type on its recorded topic with `qos` (what the replay
/// offers, decision 0027), or why the channel cannot be passed on.
pub fn publisher(
    node: &mut Node,
    args: &RosArgs,
    channel: &ChannelInfo,
    qos: QosProfile,
) -> Result<Result<ros2_client::Publisher<RawCdr>, String>, NodeError> {
    if channel.message_encoding != "cdr" {
        return Ok(Err(format!("message encoding {:?} is not cdr", channel.message_encoding)));
    }
    let Some(type_name) = message_type_name(&channel.type_name) else {
        return Ok(Err(format!("type {:?} is not a pkg/msg/Name message type", channel.type_name)));
    };
    if channel.schema_encoding == "ros2msg" {
        match crate::interface::type_hash::rihs01_of(&channel.type_name, &channel.schema) {
            Ok(hash) => announce_type_hash(&type_name, &hash),
            Err(e) => log::warn!("{}: no type hash announced ({e})", channel.topic),
        }
    }
    let topic = dds_topic_of_type(node, args, &channel.topic, type_name, &qos)?;
    let publisher = node
        .create_publisher::<RawCdr>(&topic, Some(qos))
        .map_err(|e| NodeError::Io(format!("publisher on {}: {e}", channel.topic)))?;
    Ok(Ok(publisher))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_payload_is_what_follows_a_little_endian_cdr_header() {
        assert_eq!(payload(&[0, 1, 0, 0, 7, 8]), Ok(&[7u8, 8][..]));
        assert!(payload(&[0, 0, 0, 0, 7]).unwrap_err().contains("not little-endian"));
        assert!(payload(&[0, 1]).unwrap_err().contains("shorter"));
    }

    #[test]
    fn raw_bytes_serialize_unchanged() {
        let bytes = vec![1, 2, 3, 4, 5];
        let encoded = crate::interface::encode(&RawCdr(bytes.clone())).unwrap();
        assert_eq!(encoded[4..], bytes[..]);
    }

    #[test]
    fn only_message_types_are_named() {
        assert_eq!(
            message_type_name("my_pkg/msg/Odd").map(|t| t.dds_msg_type()),
            Some("my_pkg::msg::dds_::Odd_".into())
        );
        assert!(message_type_name("my_pkg/srv/Odd").is_none());
        assert!(message_type_name("Odd").is_none());
    }
}
