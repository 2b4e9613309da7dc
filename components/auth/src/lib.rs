//! Authenticated commands. LCM is multicast UDP without authentication, so
//! every message that makes something move or stop moving
//! (`ARM_TRAJECTORY_<ARM>`, `GRIPPER_COMMAND_<ARM>`, a `TMA_ESTOP` release,
//! `TMA_TASK_REQUEST`) carries a `tma.auth_t` as its last field: the sender's
//! name, the addressee's session, a sequence number and an HMAC-SHA256 over
//! the message's encoded bytes with the MAC zeroed. The MAC is therefore the
//! encoded message's last 32 bytes, which is all another implementation needs.
//!
//! Freshness survives restarts on both sides: the session is the addressee's
//! boot nonce (`heartbeat_t.session`, and `arm_status_t.session` for a
//! bridge), so a recorded command played onto a freshly started process is
//! refused as replayed; the sequence is the signing time in µs (or the
//! previous one + 1), so a restarted sender is newer than its old self.

#![warn(missing_docs)]

use hmac::{Hmac, Mac};
use sha2::Sha256;
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::Arc;
use tma_lcmtypes::tma;
use tma_lcmtypes::Message;

/// Bytes of the MAC, the last bytes of every signed message.
pub const MAC_LEN: usize = 32;
/// Bytes of a key.
pub const KEY_LEN: usize = 32;
/// The task planner's default name: a task request names its session.
pub const TASK_PLANNER_NAME: &str = "tma-task-planner";

/// The cell's shared secret (32 bytes, hex in its file). `Debug` hides it.
#[derive(Clone)]
pub struct Key([u8; KEY_LEN]);

impl fmt::Debug for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Key(…)")
    }
}

/// Why a key file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    /// No file there.
    #[error("no key file at {path} (make one with `tma key new --key-file {path}`, then copy it to every machine of the cell)")]
    Missing {
        /// The path tried.
        path: PathBuf,
    },
    /// It could not be read or written.
    #[error("key file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Its content is not 64 hex digits.
    #[error("key file {path}: expected 64 hex digits (32 bytes) on one line, found {found}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What was found instead.
        found: String,
    },
    /// Others may read it.
    #[error("key file {path} may be read by others (mode {mode:o}): `chmod 600 {path}`")]
    TooOpen {
        /// The file.
        path: PathBuf,
        /// Its permission bits.
        mode: u32,
    },
    /// `tma key new` would overwrite a key.
    #[error("key file {path} exists: pass --force to replace it (every machine of the cell needs the new one)")]
    Exists {
        /// The file.
        path: PathBuf,
    },
}

/// Where the key is read when no `--key-file` is given: `$TMA_KEY_FILE`,
/// else `$XDG_CONFIG_HOME/tma/cell.key`, else `~/.config/tma/cell.key`.
pub fn default_key_path() -> PathBuf {
    if let Some(p) = std::env::var_os("TMA_KEY_FILE").filter(|p| !p.is_empty()) {
        return PathBuf::from(p);
    }
    let config = std::env::var_os("XDG_CONFIG_HOME")
        .filter(|p| !p.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")))
        .unwrap_or_else(|| PathBuf::from("."));
    config.join("tma").join("cell.key")
}

/// `flag` if given, else [`default_key_path`].
pub fn key_path(flag: Option<&Path>) -> PathBuf {
    flag.map(Path::to_path_buf).unwrap_or_else(default_key_path)
}

impl Key {
    /// A fresh random key from the operating system.
    pub fn generate() -> std::io::Result<Key> {
        let mut k = [0u8; KEY_LEN];
        tma_bus::runtime::os_random(&mut k)?;
        Ok(Key(k))
    }

    /// Reads the key at `path`, refusing a file that others may read.
    pub fn load(path: &Path) -> Result<Key, KeyError> {
        use std::os::unix::fs::PermissionsExt;
        let io = |source| KeyError::Io {
            path: path.to_path_buf(),
            source,
        };
        let meta = match std::fs::metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(KeyError::Missing {
                    path: path.to_path_buf(),
                })
            }
            r => r.map_err(io)?,
        };
        let mode = meta.permissions().mode() & 0o777;
        if mode & 0o077 != 0 {
            return Err(KeyError::TooOpen {
                path: path.to_path_buf(),
                mode,
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        Self::from_hex(text.trim()).ok_or_else(|| KeyError::Malformed {
            path: path.to_path_buf(),
            found: describe(text.trim()),
        })
    }

    /// Writes a fresh key to `path` (mode 600, parent folders made), unless
    /// one is there and `force` is not set.
    pub fn write_new(path: &Path, force: bool) -> Result<Key, KeyError> {
        use std::io::Write;
        use std::os::unix::fs::OpenOptionsExt;
        let io = |source| KeyError::Io {
            path: path.to_path_buf(),
            source,
        };
        if path.exists() && !force {
            return Err(KeyError::Exists {
                path: path.to_path_buf(),
            });
        }
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let key = Key::generate().map_err(io)?;
        let tmp = path.with_extension("key.new");
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .mode(0o600)
            .open(&tmp)
            .map_err(io)?;
        writeln!(f, "{}", key.to_hex()).map_err(io)?;
        f.sync_all().map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)?;
        Ok(key)
    }

    /// The key from 64 hex digits.
    pub fn from_hex(hex: &str) -> Option<Key> {
        let b = hex.as_bytes();
        if b.len() != 2 * KEY_LEN {
            return None;
        }
        let digit = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
        let mut k = [0u8; KEY_LEN];
        for (i, pair) in b.chunks(2).enumerate() {
            k[i] = digit(pair[0])? << 4 | digit(pair[1])?;
        }
        Some(Key(k))
    }

    /// The key as 64 lowercase hex digits, as its file holds it.
    pub fn to_hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }

    fn mac(&self) -> Hmac<Sha256> {
        // HMAC takes a key of any length; 32 bytes cannot fail.
        Hmac::<Sha256>::new_from_slice(&self.0).expect("HMAC accepts any key length")
    }
}

/// What a malformed key file holds, without printing a secret.
fn describe(text: &str) -> String {
    if text.is_empty() {
        "an empty file".into()
    } else if text.chars().all(|c| c.is_ascii_hexdigit()) {
        format!("{} hex digits", text.len())
    } else {
        format!("{} characters, not all hex digits", text.chars().count())
    }
}

/// A command message that carries a `tma.auth_t` as its last field.
pub trait Signed: Message + Clone {
    /// Its authentication block.
    fn auth(&self) -> &tma::Auth;
    /// Its authentication block, to fill.
    fn auth_mut(&mut self) -> &mut tma::Auth;
}

macro_rules! signed {
    ($($t:ty),*) => {$(
        impl Signed for $t {
            fn auth(&self) -> &tma::Auth { &self.auth }
            fn auth_mut(&mut self) -> &mut tma::Auth { &mut self.auth }
        }
    )*};
}
signed!(
    tma::JointTrajectory,
    tma::GripperCommand,
    tma::Estop,
    tma::TaskRequest
);

/// The MAC of `msg`: HMAC-SHA256 of its encoding with the MAC zeroed.
fn mac_of<M: Signed>(key: &Key, msg: &M) -> Result<Hmac<Sha256>, tma_lcmtypes::EncodeError> {
    let mut zeroed = msg.clone();
    zeroed.auth_mut().mac = [0; MAC_LEN];
    let bytes = zeroed.encode()?;
    let mut mac = key.mac();
    mac.update(&bytes);
    Ok(mac)
}

/// Signs the commands of one sender.
#[derive(Debug)]
pub struct Signer {
    key: Key,
    sender: String,
    last: AtomicI64,
}

impl Signer {
    /// Signs as `sender` (the process name) with `key`.
    pub fn new(key: Key, sender: &str) -> Self {
        Self {
            key,
            sender: sender.to_string(),
            last: AtomicI64::new(0),
        }
    }

    /// Fills `msg`'s auth block for the addressee's `session`: the sender,
    /// the next sequence number and the MAC.
    pub fn sign<M: Signed>(
        &self,
        msg: &mut M,
        session: i64,
    ) -> Result<(), tma_lcmtypes::EncodeError> {
        let now = tma_bus::runtime::now_utime();
        let next = |p: i64| now.max(p + 1);
        // The closure always answers, so the update cannot fail.
        let prev = self
            .last
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |p| Some(next(p)))
            .unwrap_or_else(|p| p);
        *msg.auth_mut() = tma::Auth {
            sender: self.sender.clone(),
            session,
            sequence: next(prev),
            mac: [0; MAC_LEN],
        };
        msg.auth_mut().mac = mac_of(&self.key, msg)?.finalize().into_bytes().into();
        Ok(())
    }
}

/// Whether a receiver takes unsigned commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Policy {
    /// Only authenticated ones (the hardware bridge, the planners).
    Require,
    /// Unsigned ones too, said as such (the sim bridge, `--insecure`).
    AcceptUnsigned,
}

/// How a command was accepted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Accepted {
    /// Its MAC, session and sequence are right; signed by this sender.
    Authenticated(String),
    /// It carries no MAC and the policy takes that.
    Unsigned,
    /// It is signed but this receiver has no key to check it.
    Unverified(String),
}

impl fmt::Display for Accepted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Accepted::Authenticated(s) => write!(f, "authenticated, from {s}"),
            Accepted::Unsigned => f.write_str("unsigned"),
            Accepted::Unverified(s) => write!(f, "signed by {s}, not verified (no key)"),
        }
    }
}

/// Why a command was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AuthRefusal {
    /// No MAC, and the receiver requires one.
    #[error("unsigned: the command carries no MAC and this receiver requires authenticated commands (--insecure takes unsigned ones)")]
    Unsigned,
    /// The MAC does not match: another key, or bytes changed on the way.
    #[error("forged: the MAC does not match (another key, or the bytes were altered); it claims to be from {0:?}")]
    Forged(String),
    /// Not for this session, or not newer than the sender's last.
    #[error("replayed: {0}")]
    Replayed(String),
}

/// Commands refused so far, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Refusals {
    /// Without a MAC.
    pub unsigned: i32,
    /// With a MAC that does not match.
    pub forged: i32,
    /// From another session or not newer.
    pub replayed: i32,
}

/// Checks the commands one receiver gets.
#[derive(Debug)]
pub struct Verifier {
    key: Option<Key>,
    policy: Policy,
    last: HashMap<String, i64>,
    refused: Refusals,
    shared: Option<Arc<AtomicI64>>,
}

impl Verifier {
    /// A verifier with `key` (none: signed commands cannot be checked) and `policy`.
    pub fn new(key: Option<Key>, policy: Policy) -> Self {
        Self {
            key,
            policy,
            last: HashMap::new(),
            refused: Refusals::default(),
            shared: None,
        }
    }

    /// Also adds each refusal to `count` (the process's heartbeat counter,
    /// `tma_bus::runtime::Component::refused_counter`).
    pub fn share_count(mut self, count: Arc<AtomicI64>) -> Self {
        self.shared = Some(count);
        self
    }

    /// The counts of refusals so far.
    pub fn refused(&self) -> Refusals {
        self.refused
    }

    /// Accepts `msg` if it is authenticated for `session` (this receiver's,
    /// or its addressee's; 0 = not known yet) and newer than its sender's
    /// last, or unsigned under [`Policy::AcceptUnsigned`]; counts a refusal.
    pub fn check<M: Signed>(&mut self, msg: &M, session: i64) -> Result<Accepted, AuthRefusal> {
        let r = self.judge(msg, session);
        match &r {
            Err(AuthRefusal::Unsigned) => self.refused.unsigned += 1,
            Err(AuthRefusal::Forged(_)) => self.refused.forged += 1,
            Err(AuthRefusal::Replayed(_)) => self.refused.replayed += 1,
            Ok(_) => {}
        }
        if let (Err(_), Some(c)) = (&r, &self.shared) {
            c.fetch_add(1, Ordering::Relaxed);
        }
        r
    }

    fn judge<M: Signed>(&mut self, msg: &M, session: i64) -> Result<Accepted, AuthRefusal> {
        let auth = msg.auth();
        if auth.mac == [0; MAC_LEN] {
            return match self.policy {
                Policy::AcceptUnsigned => Ok(Accepted::Unsigned),
                Policy::Require => Err(AuthRefusal::Unsigned),
            };
        }
        let Some(key) = &self.key else {
            return Ok(Accepted::Unverified(auth.sender.clone()));
        };
        let mac = mac_of(key, msg).map_err(|_| AuthRefusal::Forged(auth.sender.clone()))?;
        if mac.verify_slice(&auth.mac).is_err() {
            return Err(AuthRefusal::Forged(auth.sender.clone()));
        }
        if session == 0 {
            return Err(AuthRefusal::Replayed(format!(
                "for session {}, and the addressee's session is not known yet",
                auth.session
            )));
        }
        if auth.session != session {
            return Err(AuthRefusal::Replayed(format!(
                "for session {}, not the current one {session} (a command from before a restart)",
                auth.session
            )));
        }
        let last = self.last.entry(auth.sender.clone()).or_insert(i64::MIN);
        if auth.sequence <= *last {
            return Err(AuthRefusal::Replayed(format!(
                "sequence {} is not newer than {:?}'s last, {}",
                auth.sequence, auth.sender, *last
            )));
        }
        *last = auth.sequence;
        Ok(Accepted::Authenticated(auth.sender.clone()))
    }
}

/// The sessions of the processes heard, by name, from their heartbeats:
/// what a command to one of them must name.
#[derive(Clone, Debug, Default)]
pub struct Sessions(HashMap<String, i64>);

impl Sessions {
    /// Takes the session of a heartbeat (a restarted process has a new one).
    pub fn on_heartbeat(&mut self, hb: &tma::Heartbeat) {
        if hb.session != 0 {
            self.0.insert(hb.name.clone(), hb.session);
        }
    }

    /// The latest session of `name`; 0 if it was not heard.
    pub fn of(&self, name: &str) -> i64 {
        self.0.get(name).copied().unwrap_or(0)
    }
}

/// The flags of a process that signs or checks commands.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct AuthArgs {
    /// File of the cell's key (made by `tma key new`; the key itself is never
    /// an argument) [default: $TMA_KEY_FILE, else ~/.config/tma/cell.key]
    #[arg(long)]
    pub key_file: Option<PathBuf>,
    /// Take unsigned commands too, each said as unsigned in the log; a
    /// wrongly signed one is still refused
    #[arg(long)]
    pub insecure: bool,
}

impl AuthArgs {
    /// The key file to read.
    pub fn path(&self) -> PathBuf {
        key_path(self.key_file.as_deref())
    }

    /// The key, which a process that signs needs.
    pub fn key(&self) -> Result<Key, KeyError> {
        Key::load(&self.path())
    }

    /// The verifier of a receiver whose policy is `default` unless
    /// `--insecure`: one that requires authentication needs the key; one
    /// that takes unsigned commands goes on without it, said in the log.
    pub fn verifier(&self, default: Policy) -> Result<Verifier, KeyError> {
        let policy = if self.insecure {
            Policy::AcceptUnsigned
        } else {
            default
        };
        let key = match (self.key(), policy) {
            (Ok(k), _) => Some(k),
            (Err(e), Policy::Require) => return Err(e),
            (Err(e), Policy::AcceptUnsigned) => {
                tracing::warn!(error = %e, "no key: signed commands are taken unverified");
                None
            }
        };
        Ok(Verifier::new(key, policy))
    }
}

#[cfg(test)]
mod tests;
