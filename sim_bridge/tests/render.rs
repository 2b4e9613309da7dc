//! Offscreen rendering with EGL (surfaceless Mesa) of the hand-written two-arm fixture.

mod common;

use tma_sim_bridge::mujoco::{Data, Model};
use tma_sim_bridge::render::{contact_sheet, Renderer};

#[test]
fn renders_the_fixture_headless_and_writes_png_frames() {
    let model = Model::from_xml_str(&common::two_arms()).expect("fixture");
    let mut data = Data::new(&model).expect("data");
    data.qpos_mut()[1] = -0.8;
    data.qpos_mut()[2] = 1.6;
    model.forward(&mut data).expect("forward");
    let mut r = Renderer::new(&model, 320, 240).expect("EGL + Mesa offscreen context");
    let a = r.render(&model, &mut data).expect("render");
    assert_eq!((a.width, a.height, a.rgb.len()), (320, 240, 320 * 240 * 3));
    let distinct: std::collections::HashSet<[u8; 3]> = (0..240)
        .step_by(4)
        .flat_map(|y| (0..320).step_by(4).map(move |x| (x, y)))
        .filter_map(|(x, y)| a.pixel(x, y))
        .collect();
    assert!(
        distinct.len() > 20,
        "a picture, not a blank buffer ({} colours)",
        distinct.len()
    );

    // Moving an arm changes the picture.
    data.qpos_mut()[0] = 1.2;
    model.forward(&mut data).expect("forward");
    let b = r.render(&model, &mut data).expect("render");
    let changed = a
        .rgb
        .chunks(3)
        .zip(b.rgb.chunks(3))
        .filter(|(p, q)| p != q)
        .count();
    assert!(changed > 200, "{changed} pixels changed");

    let dir = std::env::temp_dir().join(format!("tma_render_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let sheet = contact_sheet(&[a, b], 2).expect("sheet");
    let path = dir.join("sheet.png");
    sheet.write_png(&path).expect("png");
    let bytes = std::fs::read(&path).expect("read back");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    if let Ok(keep) = std::env::var("TMA_RENDER_KEEP") {
        std::fs::copy(&path, keep).expect("copy");
    }
    std::fs::remove_dir_all(&dir).ok();
}
