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

/// The compressed and the stored PNG both decode, in MuJoCo's own PNG reader
/// (lodepng, through a texture), to exactly the pixels written.
#[test]
fn png_files_decode_to_the_same_pixels_in_mujocos_png_reader() {
    use tma_sim_bridge::render::png::{encode_rgb, encode_rgb_stored};
    let (w, h) = (97u32, 61u32);
    // Flat areas, stripes, a gradient and noise: long matches, short ones and literals.
    let mut rgb = Vec::new();
    let mut noise = 12345u32;
    for y in 0..h {
        for x in 0..w {
            noise = noise.wrapping_mul(1_103_515_245).wrapping_add(12345);
            let px = match (x * 4 / w, y) {
                (0, _) => [30, 30, 30],
                (1, y) if y % 4 < 2 => [200, 10, 10],
                (1, _) => [10, 200, 10],
                (2, _) => [(x * 2) as u8, (y * 4) as u8, 128],
                _ => [(noise >> 24) as u8, (noise >> 16) as u8, (noise >> 8) as u8],
            };
            rgb.extend_from_slice(&px);
        }
    }
    let dir = std::env::temp_dir().join(format!("tma_png_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    for (name, bytes) in [
        ("fixed.png", encode_rgb(w, h, &rgb)),
        ("stored.png", encode_rgb_stored(w, h, &rgb)),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, &bytes).expect("write");
        let xml = format!(
            r#"<mujoco><asset><texture name="t" type="2d" file="{}"/></asset><worldbody/></mujoco>"#,
            path.display()
        );
        let m = Model::from_xml_str(&xml).expect("MuJoCo decodes the PNG");
        assert_eq!(m.tex_rgb(), &rgb[..], "{name}");
    }
    let fixed = encode_rgb(w, h, &rgb).len();
    let stored = encode_rgb_stored(w, h, &rgb).len();
    assert!(
        fixed < stored,
        "compression helps: {fixed} vs {stored} bytes"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `render_scenario` (what `tma render` calls): frames of a seeded scenario's
/// round and a sheet, the frames differing as the arm moves.
#[test]
fn render_scenario_writes_frames_and_a_sheet_of_a_seeded_scenario() {
    let models = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let cell = tma_cell::Cell::load(&models).expect("cell");
    let scenario = tma_cell::scenario::Scenario::random(&cell, 4, 3).expect("scenario");
    let out = std::env::temp_dir().join(format!("tma-render-scenario-{}", std::process::id()));
    let files = tma_sim_bridge::render::render_scenario(&models, &scenario, &out).expect("render");
    assert_eq!(files.len(), tma_sim_bridge::render::FRAMES + 2);
    assert!(files.last().is_some_and(|f| f.ends_with("sheet.png")));
    let first = std::fs::read(&files[0]).expect("frame 0");
    let middle = std::fs::read(&files[files.len() / 2]).expect("a middle frame");
    assert!(first.starts_with(b"\x89PNG") && first != middle);
    let _ = std::fs::remove_dir_all(&out);
}
