//! The few MAVLink 2 messages GazeRace needs to talk to ArduPilot: it hears `HEARTBEAT`
//! (armed state, flight mode), `STATUSTEXT` (pre-arm failures, mode changes),
//! `COMMAND_ACK` and `LOCAL_POSITION_NED`, and sends `HEARTBEAT` (as a ground station),
//! `COMMAND_LONG` (arm, mode, message rates), `RC_CHANNELS_OVERRIDE` and `PARAM_SET`. Frames are checked by their
//! CRC-16/MCRF4XX with each message's `CRC_EXTRA`; anything else is skipped.

/// Start byte of a MAVLink 2 frame.
const STX_V2: u8 = 0xFD;
/// Start byte of a MAVLink 1 frame (skipped whole).
const STX_V1: u8 = 0xFE;
/// Incompatibility flag: the frame carries a 13-byte signature.
const IFLAG_SIGNED: u8 = 0x01;

/// System id GazeRace sends as (a ground station's usual 255).
pub const OUR_SYSTEM_ID: u8 = 255;
/// Component id GazeRace sends as (MAV_COMP_ID_MISSIONPLANNER).
pub const OUR_COMPONENT_ID: u8 = 190;

/// `HEARTBEAT` base-mode flag: motors armed.
pub const MAV_MODE_FLAG_SAFETY_ARMED: u8 = 128;
/// `MAV_CMD_COMPONENT_ARM_DISARM`.
pub const MAV_CMD_COMPONENT_ARM_DISARM: u16 = 400;
/// `MAV_CMD_DO_SET_MODE` (param 1: 1 = custom mode, param 2: the mode number).
pub const MAV_CMD_DO_SET_MODE: u16 = 176;

const MSG_HEARTBEAT: u32 = 0;
const MSG_PARAM_VALUE: u32 = 22;
const MSG_PARAM_SET: u32 = 23;
const MSG_ATTITUDE: u32 = 30;
const MSG_LOCAL_POSITION_NED: u32 = 32;
const MSG_RC_CHANNELS_OVERRIDE: u32 = 70;
const MSG_COMMAND_LONG: u32 = 76;
const MSG_COMMAND_ACK: u32 = 77;
const MSG_STATUSTEXT: u32 = 253;

fn crc_extra(msg_id: u32) -> Option<u8> {
    match msg_id {
        MSG_HEARTBEAT => Some(50),
        MSG_PARAM_VALUE => Some(220),
        MSG_PARAM_SET => Some(168),
        MSG_ATTITUDE => Some(39),
        MSG_LOCAL_POSITION_NED => Some(185),
        MSG_RC_CHANNELS_OVERRIDE => Some(124),
        MSG_COMMAND_LONG => Some(152),
        MSG_COMMAND_ACK => Some(143),
        MSG_STATUSTEXT => Some(83),
        _ => None,
    }
}

/// CRC-16/MCRF4XX (X.25) as MAVLink computes it, continued from `crc`.
fn crc_accumulate(mut crc: u16, bytes: &[u8]) -> u16 {
    for &b in bytes {
        let mut tmp = b ^ (crc & 0xff) as u8;
        tmp ^= tmp << 4;
        crc = (crc >> 8) ^ ((tmp as u16) << 8) ^ ((tmp as u16) << 3) ^ ((tmp as u16) >> 4);
    }
    crc
}

/// A message GazeRace understands.
#[derive(Debug, Clone, PartialEq)]
pub enum Message {
    /// The vehicle's heartbeat.
    Heartbeat {
        /// MAV_TYPE (2 = quadrotor).
        vehicle_type: u8,
        /// MAV_AUTOPILOT (3 = ArduPilot).
        autopilot: u8,
        /// MAV_MODE_FLAG bits ([`MAV_MODE_FLAG_SAFETY_ARMED`]).
        base_mode: u8,
        /// The autopilot's own mode number (ArduCopter: 5 Loiter, 9 Land, …).
        custom_mode: u32,
        /// MAV_STATE.
        system_status: u8,
    },
    /// A text for the pilot.
    StatusText {
        /// MAV_SEVERITY (0 emergency … 7 debug).
        severity: u8,
        /// The text.
        text: String,
    },
    /// The answer to a command.
    CommandAck {
        /// The command answered.
        command: u16,
        /// MAV_RESULT (0 accepted, 4 failed, …).
        result: u8,
    },
    /// The vehicle's position and velocity from its EKF origin, NED (m, m/s).
    LocalPositionNed {
        /// Time since its boot, ms.
        time_boot_ms: u32,
        /// Position, m.
        position_m: [f32; 3],
        /// Velocity, m/s.
        velocity_mps: [f32; 3],
    },
    /// A parameter's value, as the vehicle reports it (the answer to a `PARAM_SET`; only
    /// read).
    ParamValue {
        /// Its name.
        name: String,
        /// Its value.
        value: f32,
    },
    /// The vehicle's attitude (only read).
    Attitude {
        /// Time since its boot, ms.
        time_boot_ms: u32,
        /// Roll, rad.
        roll_rad: f32,
        /// Pitch, rad.
        pitch_rad: f32,
        /// Yaw, rad clockwise from north.
        yaw_rad: f32,
    },
    /// Stick values that replace the radio's (GazeRace sends these; 0 = give back to the
    /// radio).
    RcChannelsOverride {
        /// Target system.
        target_system: u8,
        /// Target component.
        target_component: u8,
        /// Channels 1–8, µs.
        channels: [u16; 8],
    },
    /// Sets a parameter (GazeRace sends these).
    ParamSet {
        /// Target system.
        target_system: u8,
        /// Target component.
        target_component: u8,
        /// The parameter's name (at most 16 bytes).
        name: String,
        /// Its value (sent as MAV_PARAM_TYPE_REAL32).
        value: f32,
    },
    /// A command (GazeRace sends these).
    CommandLong {
        /// Target system.
        target_system: u8,
        /// Target component.
        target_component: u8,
        /// MAV_CMD.
        command: u16,
        /// Retransmission count.
        confirmation: u8,
        /// The seven parameters.
        params: [f32; 7],
    },
}

impl Message {
    fn id(&self) -> u32 {
        match self {
            Message::Heartbeat { .. } => MSG_HEARTBEAT,
            Message::StatusText { .. } => MSG_STATUSTEXT,
            Message::CommandAck { .. } => MSG_COMMAND_ACK,
            Message::CommandLong { .. } => MSG_COMMAND_LONG,
            Message::LocalPositionNed { .. } => MSG_LOCAL_POSITION_NED,
            Message::Attitude { .. } => MSG_ATTITUDE,
            Message::ParamValue { .. } => MSG_PARAM_VALUE,
            Message::RcChannelsOverride { .. } => MSG_RC_CHANNELS_OVERRIDE,
            Message::ParamSet { .. } => MSG_PARAM_SET,
        }
    }

    /// The payload in wire order (fields sorted by size, as MAVLink does), untrimmed.
    fn payload(&self) -> Vec<u8> {
        let mut p = Vec::with_capacity(40);
        match self {
            Message::Heartbeat {
                vehicle_type,
                autopilot,
                base_mode,
                custom_mode,
                system_status,
            } => {
                p.extend_from_slice(&custom_mode.to_le_bytes());
                p.extend_from_slice(&[*vehicle_type, *autopilot, *base_mode, *system_status, 3]);
            }
            Message::StatusText { severity, text } => {
                p.push(*severity);
                let mut t = [0u8; 50];
                let b = text.as_bytes();
                t[..b.len().min(50)].copy_from_slice(&b[..b.len().min(50)]);
                p.extend_from_slice(&t);
            }
            Message::CommandAck { command, result } => {
                p.extend_from_slice(&command.to_le_bytes());
                p.push(*result);
            }
            Message::CommandLong {
                target_system,
                target_component,
                command,
                confirmation,
                params,
            } => {
                for v in params {
                    p.extend_from_slice(&v.to_le_bytes());
                }
                p.extend_from_slice(&command.to_le_bytes());
                p.extend_from_slice(&[*target_system, *target_component, *confirmation]);
            }
            Message::LocalPositionNed {
                time_boot_ms,
                position_m,
                velocity_mps,
            } => {
                p.extend_from_slice(&time_boot_ms.to_le_bytes());
                for v in position_m.iter().chain(velocity_mps) {
                    p.extend_from_slice(&v.to_le_bytes());
                }
            }
            Message::ParamValue { name, value } => {
                p.extend_from_slice(&value.to_le_bytes());
                p.extend_from_slice(&[0, 0, 0, 0]);
                let mut id = [0u8; 16];
                let b = name.as_bytes();
                id[..b.len().min(16)].copy_from_slice(&b[..b.len().min(16)]);
                p.extend_from_slice(&id);
                p.push(9);
            }
            Message::Attitude {
                time_boot_ms,
                roll_rad,
                pitch_rad,
                yaw_rad,
            } => {
                p.extend_from_slice(&time_boot_ms.to_le_bytes());
                for v in [roll_rad, pitch_rad, yaw_rad, &0.0, &0.0, &0.0] {
                    p.extend_from_slice(&v.to_le_bytes());
                }
            }
            Message::RcChannelsOverride {
                target_system,
                target_component,
                channels,
            } => {
                for c in channels {
                    p.extend_from_slice(&c.to_le_bytes());
                }
                p.extend_from_slice(&[*target_system, *target_component]);
            }
            Message::ParamSet {
                target_system,
                target_component,
                name,
                value,
            } => {
                p.extend_from_slice(&value.to_le_bytes());
                p.extend_from_slice(&[*target_system, *target_component]);
                let mut id = [0u8; 16];
                let b = name.as_bytes();
                id[..b.len().min(16)].copy_from_slice(&b[..b.len().min(16)]);
                p.extend_from_slice(&id);
                p.push(9);
            }
        }
        p
    }

    fn parse(msg_id: u32, payload: &[u8]) -> Option<Message> {
        // MAVLink 2 trims trailing zero bytes: pad back to the full length.
        let at = |i: usize| payload.get(i).copied().unwrap_or(0);
        let u16_at = |i: usize| u16::from_le_bytes([at(i), at(i + 1)]);
        let u32_at = |i: usize| u32::from_le_bytes([at(i), at(i + 1), at(i + 2), at(i + 3)]);
        Some(match msg_id {
            MSG_HEARTBEAT => Message::Heartbeat {
                custom_mode: u32_at(0),
                vehicle_type: at(4),
                autopilot: at(5),
                base_mode: at(6),
                system_status: at(7),
            },
            MSG_STATUSTEXT => {
                let raw: Vec<u8> = (1..51).map(at).take_while(|&b| b != 0).collect();
                Message::StatusText {
                    severity: at(0),
                    text: String::from_utf8_lossy(&raw).into_owned(),
                }
            }
            MSG_COMMAND_ACK => Message::CommandAck {
                command: u16_at(0),
                result: at(2),
            },
            MSG_COMMAND_LONG => Message::CommandLong {
                params: std::array::from_fn(|k| f32::from_bits(u32_at(4 * k))),
                command: u16_at(28),
                target_system: at(30),
                target_component: at(31),
                confirmation: at(32),
            },
            MSG_PARAM_VALUE => {
                let raw: Vec<u8> = (8..24).map(at).take_while(|&b| b != 0).collect();
                Message::ParamValue {
                    value: f32::from_bits(u32_at(0)),
                    name: String::from_utf8_lossy(&raw).into_owned(),
                }
            }
            MSG_ATTITUDE => {
                let f = |k: usize| f32::from_bits(u32_at(4 + 4 * k));
                Message::Attitude {
                    time_boot_ms: u32_at(0),
                    roll_rad: f(0),
                    pitch_rad: f(1),
                    yaw_rad: f(2),
                }
            }
            MSG_LOCAL_POSITION_NED => {
                let f = |k: usize| f32::from_bits(u32_at(4 + 4 * k));
                Message::LocalPositionNed {
                    time_boot_ms: u32_at(0),
                    position_m: [f(0), f(1), f(2)],
                    velocity_mps: [f(3), f(4), f(5)],
                }
            }
            _ => return None,
        })
    }

    /// The whole MAVLink 2 frame for this message, sent as GazeRace with sequence `seq`.
    pub fn encode(&self, seq: u8) -> Vec<u8> {
        let mut payload = self.payload();
        while payload.len() > 1 && payload.last() == Some(&0) {
            payload.pop();
        }
        let id = self.id();
        let mut f = vec![
            STX_V2,
            payload.len() as u8,
            0,
            0,
            seq,
            OUR_SYSTEM_ID,
            OUR_COMPONENT_ID,
            id as u8,
            (id >> 8) as u8,
            (id >> 16) as u8,
        ];
        f.extend_from_slice(&payload);
        let mut crc = crc_accumulate(0xffff, &f[1..]);
        crc = crc_accumulate(crc, &[crc_extra(id).unwrap_or(0)]);
        f.extend_from_slice(&crc.to_le_bytes());
        f
    }
}

/// A message and who sent it.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The sender's system id.
    pub system_id: u8,
    /// The sender's component id (1 = the autopilot).
    pub component_id: u8,
    /// The message.
    pub message: Message,
}

/// Reads MAVLink frames out of a byte stream (a TCP link), across reads: bytes that are not a
/// frame, frames with a bad CRC and messages GazeRace does not know are skipped (an unknown
/// message's CRC cannot be checked, so its frame is skipped whole by its length).
#[derive(Debug, Default)]
pub struct Parser {
    buf: Vec<u8>,
    /// Frames dropped for a bad CRC so far.
    pub bad_crc: u64,
}

impl Parser {
    /// Adds bytes read from the link and returns the messages now complete.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Message> {
        self.push_from(bytes)
            .into_iter()
            .map(|f| f.message)
            .collect()
    }

    /// As [`Parser::push`], with who sent each message.
    pub fn push_from(&mut self, bytes: &[u8]) -> Vec<Frame> {
        self.buf.extend_from_slice(bytes);
        let mut out = Vec::new();
        let mut i = 0;
        while i < self.buf.len() {
            let b = &self.buf[i..];
            match b[0] {
                STX_V2 => {
                    if b.len() < 10 {
                        break;
                    }
                    let len = b[1] as usize;
                    let signed = b[2] & IFLAG_SIGNED != 0;
                    let total = 10 + len + 2 + if signed { 13 } else { 0 };
                    if b.len() < total {
                        break;
                    }
                    let id = u32::from(b[7]) | u32::from(b[8]) << 8 | u32::from(b[9]) << 16;
                    match crc_extra(id) {
                        Some(extra) => {
                            let crc =
                                crc_accumulate(crc_accumulate(0xffff, &b[1..10 + len]), &[extra]);
                            if crc.to_le_bytes() == [b[10 + len], b[11 + len]] {
                                if let Some(message) = Message::parse(id, &b[10..10 + len]) {
                                    out.push(Frame {
                                        system_id: b[5],
                                        component_id: b[6],
                                        message,
                                    });
                                }
                                i += total;
                            } else {
                                // Not a frame after all (or a damaged one): resync one byte on.
                                self.bad_crc += 1;
                                i += 1;
                            }
                        }
                        None => i += total,
                    }
                }
                STX_V1 => {
                    if b.len() < 2 {
                        break;
                    }
                    let total = 8 + b[1] as usize;
                    if b.len() < total {
                        break;
                    }
                    i += total;
                }
                _ => i += 1,
            }
        }
        self.buf.drain(..i);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(s: &str) -> Vec<u8> {
        (0..s.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
            .collect()
    }

    // Byte-exact samples from pymavlink 2.4.50 (ardupilotmega dialect, MAVLink 2).

    #[test]
    fn an_arm_command_is_byte_exact() {
        let m = Message::CommandLong {
            target_system: 1,
            target_component: 1,
            command: MAV_CMD_COMPONENT_ARM_DISARM,
            confirmation: 0,
            params: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        };
        let want = hex(
            "fd20000000ffbe4c00000000803f000000000000000000000000000000000000000000000000900101019e4e",
        );
        assert_eq!(m.encode(0), want);
        assert_eq!(Parser::default().push(&want), vec![m]);
    }

    #[test]
    fn heartbeat_statustext_and_ack_are_read_across_chunks_and_noise() {
        let hb = hex("fd0900000001010000000500000002039103038035");
        let st = hex(
            "fd1f0000000101fd00000650726541726d3a204e65656420506f736974696f6e20457374696d6174658e46",
        );
        let ack = hex("fd0200000001014d00009001a058");
        // Bytes before the first frame (a link joined mid-stream) are skipped.
        let mut stream = vec![0x00, 0x55, 0x13];
        stream.extend(&hb);
        stream.extend(&st);
        stream.extend(&ack);
        let mut p = Parser::default();
        let mut got = Vec::new();
        for chunk in stream.chunks(7) {
            got.extend(p.push(chunk));
        }
        assert_eq!(
            got,
            vec![
                Message::Heartbeat {
                    vehicle_type: 2,
                    autopilot: 3,
                    base_mode: 0x91,
                    custom_mode: 5,
                    system_status: 3,
                },
                Message::StatusText {
                    severity: 6,
                    text: "PreArm: Need Position Estimate".into(),
                },
                Message::CommandAck {
                    command: 400,
                    result: 0,
                },
            ]
        );
    }

    #[test]
    fn rc_override_param_set_heartbeat_and_local_position_are_byte_exact() {
        let rc = Message::RcChannelsOverride {
            target_system: 1,
            target_component: 1,
            channels: [1500, 1400, 1000, 1600, 0, 0, 0, 0],
        };
        assert_eq!(
            rc.encode(0),
            hex("fd12000000ffbe460000dc057805e803400600000000000000000101f69f")
        );
        let ps = Message::ParamSet {
            target_system: 1,
            target_component: 1,
            name: "FENCE_RADIUS".into(),
            value: 50.0,
        };
        assert_eq!(
            ps.encode(0),
            hex("fd17000000ffbe17000000004842010146454e43455f5241444955530000000009aac2")
        );
        let hb = Message::Heartbeat {
            vehicle_type: 6,
            autopilot: 8,
            base_mode: 0,
            custom_mode: 0,
            system_status: 4,
        };
        assert_eq!(
            hb.encode(0),
            hex("fd09000000ffbe0000000000000006080004033d48")
        );
        let lp =
            hex("fd1c0000000101200000e80300000000803f000000c0000060c00000003f00000000000080bec153");
        assert_eq!(
            Parser::default().push(&lp),
            vec![Message::LocalPositionNed {
                time_boot_ms: 1000,
                position_m: [1.0, -2.0, -3.5],
                velocity_mps: [0.5, 0.0, -0.25],
            }]
        );
    }

    #[test]
    fn a_damaged_frame_is_skipped_and_the_next_one_read() {
        let mut hb = hex("fd0900000001010000000500000002039103038035");
        hb[12] ^= 0x40;
        let ack = hex("fd0200000001014d00009001a058");
        let mut p = Parser::default();
        let mut stream = hb.clone();
        stream.extend(&ack);
        let got = p.push(&stream);
        assert_eq!(got.len(), 1);
        assert!(matches!(got[0], Message::CommandAck { command: 400, .. }));
        assert!(p.bad_crc >= 1);
    }
}
