use super::*;
use crate::error::Error;
use crate::modbus_client::ModbusClient;

fn server(cfg: EmuConfig) -> (String, Arc<AtomicBool>) {
    let stop = Arc::new(AtomicBool::new(false));
    let (addr, _h) = spawn("127.0.0.1:0", cfg, stop.clone()).unwrap();
    (addr.to_string(), stop)
}

fn status(c: &mut ModbusClient) -> crate::Result<Status> {
    let mut regs = [0u16; REGISTERS];
    c.read_input_registers(0, &mut regs)?;
    Ok(Status::from_registers(&regs))
}

fn wait_for(c: &mut ModbusClient, what: impl Fn(&Status) -> bool) -> Status {
    let end = Instant::now() + Duration::from_secs(20);
    loop {
        if let Ok(s) = status(c) {
            if what(&s) {
                return s;
            }
        }
        assert!(Instant::now() < end, "timed out");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn activates_closes_on_the_object_and_opens() {
    let (addr, stop) = server(EmuConfig {
        activation_s: 0.1,
        object_at: Some(120),
        ..EmuConfig::default()
    });
    let mut c = ModbusClient::new(&addr, 0, Duration::from_secs(2));
    let s = status(&mut c).unwrap();
    assert!(!s.activated && s.imc == 0);
    let act = Request {
        activate: true,
        ..Request::default()
    };
    c.write_registers(0, &act.to_registers()).unwrap();
    let mut back = [0u16; REGISTERS];
    c.read_holding_registers(0, &mut back).unwrap();
    assert_eq!(
        back,
        act.to_registers(),
        "holding registers read back the outputs"
    );
    wait_for(&mut c, |s| s.ready());
    let close = Request {
        go: true,
        position: 255,
        speed: 255,
        force: 100,
        ..act
    };
    c.write_registers(0, &close.to_registers()).unwrap();
    let s = wait_for(&mut c, |s| s.motion != 0);
    assert_eq!(s.motion, 2, "all fingers stopped early, on the object");
    assert!(s.object_detected());
    assert!(s
        .fingers
        .iter()
        .all(|f| f.position == 120 && f.detection == 2 && f.requested == 255));
    let open = Request {
        position: 0,
        ..close
    };
    c.write_registers(0, &open.to_registers()).unwrap();
    let s = wait_for(&mut c, |s| s.motion == 3);
    assert!(s
        .fingers
        .iter()
        .all(|f| f.position == 0 && f.detection == 3));
    assert!(!s.object_detected());
    stop.store(true, Ordering::Relaxed);
}

#[test]
fn exceptions_keep_the_connection_and_out_of_range_is_refused() {
    let (addr, stop) = server(EmuConfig {
        exception_every: 3,
        ..EmuConfig::default()
    });
    let mut c = ModbusClient::new(&addr, 0, Duration::from_secs(2));
    status(&mut c).unwrap();
    status(&mut c).unwrap();
    let e = status(&mut c).unwrap_err();
    assert!(
        matches!(
            e,
            Error::ModbusException {
                function: 4,
                code: 6,
                ..
            }
        ),
        "{e}"
    );
    assert!(c.connected(), "an exception is an answer in step");
    status(&mut c).unwrap();
    let mut nine = [0u16; 9];
    let e = c.read_input_registers(0, &mut nine).unwrap_err();
    assert!(matches!(e, Error::ModbusException { code: 2, .. }), "{e}");
    assert_eq!(c.connections(), 1);
    stop.store(true, Ordering::Relaxed);
}

#[test]
fn a_dropped_connection_is_an_error_then_reconnects() {
    let (addr, stop) = server(EmuConfig {
        drop_every: 2,
        ..EmuConfig::default()
    });
    let mut c = ModbusClient::new(&addr, 0, Duration::from_secs(2));
    status(&mut c).unwrap();
    let e = status(&mut c).unwrap_err();
    assert!(matches!(e, Error::ModbusIo { op: "read", .. }), "{e}");
    assert!(!c.connected());
    status(&mut c).unwrap();
    assert_eq!(c.connections(), 2);
    stop.store(true, Ordering::Relaxed);
}

#[test]
fn a_server_that_is_not_there_is_an_error_not_a_hang() {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    drop(l);
    let mut c = ModbusClient::new(&addr, 0, Duration::from_millis(300));
    let e = status(&mut c).unwrap_err();
    assert!(matches!(e, Error::ModbusIo { op: "connect", .. }), "{e}");
}

#[test]
fn go_without_activation_is_fault_7() {
    let mut m = GripperModel::new(EmuConfig::default());
    let r = Request {
        go: true,
        position: 255,
        ..Request::default()
    };
    m.write(0, &r.to_registers()).unwrap();
    m.advance(0.01);
    assert_eq!(m.status().fault, 0x07);
    assert_eq!(m.write(7, &[0, 0]), Err(crate::modbus::EX_ILLEGAL_ADDRESS));
}
