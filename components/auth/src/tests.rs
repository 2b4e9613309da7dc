use super::*;
use tma_lcmtypes::tma::{Estop, GripperCommand, JointTrajectory, TaskRequest};

fn key(byte: u8) -> Key {
    Key([byte; KEY_LEN])
}

fn trajectory() -> JointTrajectory {
    JointTrajectory {
        utime: 1,
        trajectory_id: 7,
        arm: "left".into(),
        start_utime: 0,
        num_points: 2,
        num_joints: 1,
        time_s: vec![0.0, 1.0],
        position: vec![vec![0.0], vec![0.1]],
        velocity: vec![vec![0.0], vec![0.0]],
        ..Default::default()
    }
}

const SESSION: i64 = 0x1234_5678;

#[test]
fn a_signed_command_is_accepted_once() {
    let signer = Signer::new(key(1), "gmp");
    let mut v = Verifier::new(Some(key(1)), Policy::Require);
    let mut m = trajectory();
    signer.sign(&mut m, SESSION).unwrap();
    assert_eq!(
        v.check(&m, SESSION),
        Ok(Accepted::Authenticated("gmp".into()))
    );
    // The same bytes again: not newer.
    let again = v.check(&m, SESSION).unwrap_err();
    assert!(matches!(again, AuthRefusal::Replayed(_)), "{again}");
    assert!(again.to_string().contains("not newer"), "{again}");
    let mut next = trajectory();
    signer.sign(&mut next, SESSION).unwrap();
    assert!(next.auth.sequence > m.auth.sequence);
    assert!(v.check(&next, SESSION).is_ok());
    assert_eq!(
        v.refused(),
        Refusals {
            replayed: 1,
            ..Default::default()
        }
    );
}

#[test]
fn another_key_or_any_changed_bit_is_forged() {
    let mut m = trajectory();
    Signer::new(key(2), "intruder")
        .sign(&mut m, SESSION)
        .unwrap();
    let mut v = Verifier::new(Some(key(1)), Policy::Require);
    assert_eq!(
        v.check(&m, SESSION),
        Err(AuthRefusal::Forged("intruder".into()))
    );

    let mut good = trajectory();
    Signer::new(key(1), "gmp").sign(&mut good, SESSION).unwrap();
    let bytes = good.encode().unwrap();
    let mut decodable = 0;
    for bit in 0..bytes.len() * 8 {
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        // A flipped bit either breaks the encoding or the MAC; never accepted.
        if let Ok(t) = JointTrajectory::decode(&b) {
            decodable += 1;
            let mut fresh = Verifier::new(Some(key(1)), Policy::Require);
            let r = fresh.check(&t, SESSION);
            assert!(matches!(r, Err(AuthRefusal::Forged(_))), "bit {bit}: {r:?}");
        }
    }
    assert!(decodable > bytes.len() * 4, "most flips still decode");
}

#[test]
fn a_command_for_another_session_is_replayed_and_a_restarted_sender_is_newer() {
    let mut old = trajectory();
    Signer::new(key(1), "gmp").sign(&mut old, SESSION).unwrap();
    let mut v = Verifier::new(Some(key(1)), Policy::Require);
    let e = v.check(&old, SESSION + 1).unwrap_err();
    assert!(e.to_string().starts_with("replayed: for session"), "{e}");
    assert!(matches!(v.check(&old, 0), Err(AuthRefusal::Replayed(_))));
    // The sender restarts: its new signer starts from the clock, past the old.
    assert!(v.check(&old, SESSION).is_ok());
    std::thread::sleep(std::time::Duration::from_millis(2));
    let mut after = trajectory();
    Signer::new(key(1), "gmp")
        .sign(&mut after, SESSION)
        .unwrap();
    assert!(v.check(&after, SESSION).is_ok());
}

#[test]
fn unsigned_commands_follow_the_policy() {
    let m = trajectory();
    let mut strict = Verifier::new(Some(key(1)), Policy::Require);
    assert_eq!(strict.check(&m, SESSION), Err(AuthRefusal::Unsigned));
    assert_eq!(strict.refused().unsigned, 1);
    let mut lax = Verifier::new(Some(key(1)), Policy::AcceptUnsigned);
    assert_eq!(lax.check(&m, SESSION), Ok(Accepted::Unsigned));
    // Signed but forged is refused even where unsigned is taken.
    let mut f = trajectory();
    Signer::new(key(3), "x").sign(&mut f, SESSION).unwrap();
    assert!(matches!(
        lax.check(&f, SESSION),
        Err(AuthRefusal::Forged(_))
    ));
    let mut keyless = Verifier::new(None, Policy::AcceptUnsigned);
    assert_eq!(
        keyless.check(&f, SESSION),
        Ok(Accepted::Unverified("x".into()))
    );
}

#[test]
fn every_command_type_signs_and_its_mac_is_its_last_32_bytes() {
    let signer = Signer::new(key(4), "run");
    let mut v = Verifier::new(Some(key(4)), Policy::Require);
    let mut g = GripperCommand::default();
    let mut e = Estop::default();
    let mut t = TaskRequest::default();
    signer.sign(&mut g, SESSION).unwrap();
    signer.sign(&mut e, SESSION).unwrap();
    signer.sign(&mut t, SESSION).unwrap();
    assert!(v.check(&g, SESSION).is_ok());
    assert!(v.check(&e, SESSION).is_ok());
    assert!(v.check(&t, SESSION).is_ok());
    let bytes = t.encode().unwrap();
    assert_eq!(bytes[bytes.len() - MAC_LEN..], t.auth.mac);
    // The MAC as another implementation computes it: HMAC-SHA256 of the
    // bytes with those 32 zeroed (RFC 2104 by hand over sha2).
    let mut zeroed = bytes.clone();
    let n = zeroed.len();
    zeroed[n - MAC_LEN..].fill(0);
    assert_eq!(rfc2104(&[4; KEY_LEN], &zeroed), t.auth.mac);
}

/// HMAC-SHA256 from its definition, H((K ⊕ opad) ‖ H((K ⊕ ipad) ‖ m)).
fn rfc2104(key: &[u8; KEY_LEN], m: &[u8]) -> [u8; 32] {
    use sha2::Digest;
    let mut k = [0u8; 64];
    k[..KEY_LEN].copy_from_slice(key);
    let pad = |p: u8| k.iter().map(|b| b ^ p).collect::<Vec<u8>>();
    let inner = Sha256::new()
        .chain_update(pad(0x36))
        .chain_update(m)
        .finalize();
    Sha256::new()
        .chain_update(pad(0x5c))
        .chain_update(inner)
        .finalize()
        .into()
}

#[test]
fn key_files_round_trip_and_bad_ones_say_why() {
    use std::os::unix::fs::PermissionsExt;
    let dir = std::env::temp_dir().join(format!("tma-key-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let path = dir.join("sub/cell.key");
    let missing = Key::load(&path).unwrap_err();
    assert!(matches!(missing, KeyError::Missing { .. }), "{missing}");
    assert!(missing.to_string().contains("tma key new"), "{missing}");
    let k = Key::write_new(&path, false).unwrap();
    assert_eq!(Key::load(&path).unwrap().to_hex(), k.to_hex());
    let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    assert!(matches!(
        Key::write_new(&path, false),
        Err(KeyError::Exists { .. })
    ));
    let k2 = Key::write_new(&path, true).unwrap();
    assert_ne!(k2.to_hex(), k.to_hex());
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644)).unwrap();
    let open = Key::load(&path).unwrap_err();
    assert!(open.to_string().contains("chmod 600"), "{open}");
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
    std::fs::write(&path, "abc\n").unwrap();
    let bad = Key::load(&path).unwrap_err();
    assert!(bad.to_string().contains("found 3 hex digits"), "{bad}");
    assert!(!format!("{k2:?}").contains(&k2.to_hex()[..8]));
    let _ = std::fs::remove_dir_all(&dir);
}
