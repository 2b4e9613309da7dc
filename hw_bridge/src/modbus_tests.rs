use super::*;

#[test]
fn write_request_has_the_documented_bytes() {
    let mut out = Vec::new();
    write_request(0x0102, 0, 0, &[0x0900, 0x0000, 0x00ff], &mut out);
    assert_eq!(
        out,
        [0x01, 0x02, 0, 0, 0, 13, 0, 16, 0, 0, 0, 3, 6, 0x09, 0x00, 0, 0, 0, 0xff]
    );
    let (h, pdu) = split_frame(&out).unwrap();
    assert_eq!((h.tid, h.unit, h.pdu_len), (0x0102, 0, 12));
    assert_eq!(
        parse_request(pdu),
        Request::Write {
            addr: 0,
            values: vec![0x0900, 0, 0xff]
        }
    );
}

#[test]
fn read_round_trip_between_client_and_server_halves() {
    let mut req = Vec::new();
    read_request(7, 9, FC_READ_INPUT, 0, 8, &mut req);
    assert_eq!(req, [0, 7, 0, 0, 0, 6, 9, 4, 0, 0, 0, 8]);
    let (h, pdu) = split_frame(&req).unwrap();
    let Request::Read { fc, addr, count } = parse_request(pdu) else {
        panic!("not a read")
    };
    assert_eq!((fc, addr, count, h.unit), (FC_READ_INPUT, 0, 8, 9));
    let regs: Vec<u16> = (0..8).map(|k| 0x1100 + k).collect();
    let mut resp = Vec::new();
    read_response(h.tid, h.unit, fc, &regs, &mut resp);
    let (h2, pdu2) = split_frame(&resp).unwrap();
    let mut out = [0u16; 8];
    parse_read_response(&h2, pdu2, 7, FC_READ_INPUT, &mut out).unwrap();
    assert_eq!(out.to_vec(), regs);
    // The wrong transaction or too few registers are frame errors.
    assert!(matches!(
        parse_read_response(&h2, pdu2, 8, FC_READ_INPUT, &mut out),
        Err(Error::ModbusFrame { .. })
    ));
    let mut nine = [0u16; 9];
    assert!(matches!(
        parse_read_response(&h2, pdu2, 7, FC_READ_INPUT, &mut nine),
        Err(Error::ModbusFrame { .. })
    ));
}

#[test]
fn exceptions_are_decoded_with_their_names() {
    let mut resp = Vec::new();
    exception_response(3, 0, FC_WRITE_MULTIPLE, EX_DEVICE_BUSY, &mut resp);
    assert_eq!(resp, [0, 3, 0, 0, 0, 3, 0, 0x90, 6]);
    let (h, pdu) = split_frame(&resp).unwrap();
    let e = parse_write_response(&h, pdu, 3, 0, 8).unwrap_err();
    assert!(
        matches!(
            e,
            Error::ModbusException {
                function: 16,
                code: 6,
                name: "server device busy"
            }
        ),
        "{e}"
    );
    let mut out = [0u16; 2];
    let e = parse_read_response(&h, pdu, 3, FC_READ_INPUT, &mut out).unwrap_err();
    assert!(
        matches!(e, Error::ModbusFrame { .. }),
        "an exception to another function is a frame error: {e}"
    );
}

#[test]
fn servers_refuse_what_they_cannot_do() {
    assert_eq!(
        parse_request(&[5, 0, 1, 0xff, 0]),
        Request::Refuse {
            fc: 5,
            code: EX_ILLEGAL_FUNCTION
        }
    );
    assert_eq!(
        parse_request(&[4, 0, 0, 0, 0]),
        Request::Refuse {
            fc: 4,
            code: EX_ILLEGAL_VALUE
        }
    );
    assert_eq!(
        parse_request(&[4, 0, 0, 0, 126]),
        Request::Refuse {
            fc: 4,
            code: EX_ILLEGAL_VALUE
        }
    );
    assert_eq!(
        parse_request(&[16, 0, 0, 0, 2, 4, 0, 1]),
        Request::Refuse {
            fc: 16,
            code: EX_ILLEGAL_VALUE
        }
    );
    assert_eq!(
        parse_request(&[]),
        Request::Refuse {
            fc: 0,
            code: EX_ILLEGAL_FUNCTION
        }
    );
}

#[test]
fn bad_headers_are_refused() {
    assert!(parse_header(&[0, 1, 0, 1, 0, 6, 0]).is_err(), "protocol 1");
    assert!(parse_header(&[0, 1, 0, 0, 0, 1, 0]).is_err(), "length 1");
    assert!(parse_header(&[0, 1, 0, 0, 1, 0, 0]).is_err(), "length 256");
    assert!(split_frame(&[0, 1, 0, 0, 0, 6, 0, 4]).is_err(), "short PDU");
    let mut resp = Vec::new();
    write_response(1, 0, 0, 8, &mut resp);
    let (h, pdu) = split_frame(&resp).unwrap();
    assert!(parse_write_response(&h, pdu, 1, 0, 8).is_ok());
    assert!(
        parse_write_response(&h, pdu, 1, 0, 7).is_err(),
        "echo mismatch"
    );
}
