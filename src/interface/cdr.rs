//! CDR (XCDR1, little endian) with the 4-byte encapsulation header `00 01 00 00`, as ROS 2
//! puts on the wire and rosbag2 stores.

use crate::error::InterfaceError;
use byteorder::LittleEndian;
use serde::{de::DeserializeOwned, Serialize};

/// Encapsulation header: CDR_LE, options 0.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Header + CDR body of a message.
pub fn encode<T: Serialize>(msg: &T) -> Result<Vec<u8>, InterfaceError> {
    let body = cdr_encoding::to_vec::<T, LittleEndian>(msg).map_err(|e| InterfaceError::Encode(e.to_string()))?;
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&body);
    Ok(out)
}

/// Decodes header + body; rejects other encapsulations, truncated data and trailing bytes
/// beyond CDR padding.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, InterfaceError> {
    let (header, body) =
        bytes.split_at_checked(4).ok_or(InterfaceError::Decode("shorter than the 4-byte header".into()))?;
    if header[..2] != CDR_LE_HEADER[..2] {
        return Err(InterfaceError::Decode(format!("unsupported encapsulation {:02x}{:02x}", header[0], header[1])));
    }
    let (msg, used) =
        cdr_encoding::from_bytes::<T, LittleEndian>(body).map_err(|e| InterfaceError::Decode(e.to_string()))?;
    if body.len() - used > 7 {
        return Err(InterfaceError::Decode(format!("{} trailing bytes", body.len() - used)));
    }
    Ok(msg)
}
