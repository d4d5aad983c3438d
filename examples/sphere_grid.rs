//! Writes the scale test of issue 15: a `N × N` grid of spheres (default 1000 × 1000 = 1,000,000)
//! with hashed heights and radii, as a point cloud, the inbetween scene that renders it, and the
//! same spheres and view for POV-Ray 3.7:
//!
//! ```text
//! cargo run --release --example sphere_grid -- out/grid [N]
//! inbetween render out/grid/grid.toml --out out/grid/ours_####.png --threads 2
//! povray +Iout/grid/grid.pov +Oout/grid/povray.png +W1280 +H720 -A +WT2 -D
//! ```
//!
//! Files: `grid.csv` (`x,y,z,radius`, the cloud `shape = { spheres = ... }` reads), `grid.toml`
//! (1280x720, 1 sample, one point light with shadows, Lambert only, depth 1), `grid.inc` (one
//! `sphere { <x, y, z>, r }` a line) and `grid.pov` (the same camera, light and colours; POV-Ray is
//! left-handed, so its z is ours negated and its `angle` is the horizontal field of view). The
//! grid lies on the xz-plane with spacing 0.1 around the origin; the camera looks across it from
//! a low angle. Never committed: it is about 40 MB of text.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

/// Murmur3's 64-bit finalizer: a hash of the cell and the dimension.
fn hash(i: u64, j: u64, dim: u64) -> f64 {
    let mut h = i
        .wrapping_mul(0x9e37_79b9_7f4a_7c15)
        .wrapping_add(j.wrapping_mul(0xc2b2_ae3d_27d4_eb4f))
        .wrapping_add(dim.wrapping_mul(0x1656_67b1_9e37_79f9));
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^= h >> 33;
    h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    h ^= h >> 33;
    (h >> 11) as f64 / (1u64 << 53) as f64
}

const FOV_Y_DEG: f64 = 30.0;
const CAMERA: [f64; 3] = [0.0, 4.0, 60.0];
const LOOK_AT: [f64; 3] = [0.0, 0.0, 10.0];
const LIGHT: [f64; 3] = [30.0, 60.0, 40.0];

fn main() -> std::io::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().unwrap_or_else(|| "out/grid".into()));
    let n: u64 = args.next().map_or(1000, |s| s.parse().expect("N: a count"));
    std::fs::create_dir_all(&dir)?;
    let mut csv = BufWriter::new(File::create(dir.join("grid.csv"))?);
    let mut inc = BufWriter::new(File::create(dir.join("grid.inc"))?);
    writeln!(csv, "x,y,z,radius")?;
    let spacing = 0.1;
    let half = (n as f64 - 1.0) * spacing / 2.0;
    for i in 0..n {
        for j in 0..n {
            let r = 0.02 + 0.03 * hash(i, j, 0);
            let y = r + 0.25 * hash(i, j, 1);
            let x = i as f64 * spacing - half;
            let z = j as f64 * spacing - half;
            writeln!(csv, "{x:.4},{y:.4},{z:.4},{r:.4}")?;
            writeln!(inc, "sphere {{ <{x:.4}, {y:.4}, {:.4}>, {r:.4} }}", -z)?;
        }
    }
    csv.flush()?;
    inc.flush()?;

    let [cx, cy, cz] = CAMERA;
    let [lx, ly, lz] = LOOK_AT;
    let [px, py, pz] = LIGHT;
    std::fs::write(
        dir.join("grid.toml"),
        format!(
            "# {n} x {n} spheres on a grid (examples/sphere_grid.rs)\n\
             [render]\nresolution = [1280, 720]\nsamples = 1\nmax_depth = 1\nframes = [0, 0]\n\
             background = [0.6, 0.7, 0.9]\nambient = [0.05, 0.05, 0.05]\n\n\
             [camera]\nposition = [{cx}, {cy}, {cz}]\nlook_at = [{lx}, {ly}, {lz}]\nfov_deg = {FOV_Y_DEG}\n\n\
             [[lights]]\nkind = \"point\"\nposition = [{px}, {py}, {pz}]\nintensity = [6000.0, 6000.0, 6000.0]\n\n\
             [materials.grey]\nalbedo = [0.7, 0.7, 0.7]\nspecular = 0.0\n\n\
             [[objects]]\nname = \"grid\"\nshape = {{ spheres = {{ path = \"grid.csv\" }} }}\nmaterial = \"grey\"\n"
        ),
    )?;
    let fov_x = 2.0 * ((FOV_Y_DEG.to_radians() / 2.0).tan() * 1280.0 / 720.0).atan();
    std::fs::write(
        dir.join("grid.pov"),
        format!(
            "// {n} x {n} spheres on a grid (examples/sphere_grid.rs)\n\
             #version 3.7;\nglobal_settings {{ assumed_gamma 1.0 max_trace_level 1 ambient_light 0 }}\n\
             background {{ rgb <0.6, 0.7, 0.9> }}\n\
             camera {{ perspective location <{cx}, {cy}, {}> look_at <{lx}, {ly}, {}> right x*1280/720 angle {} }}\n\
             light_source {{ <{px}, {py}, {}> rgb <1, 1, 1> }}\n\
             #default {{ texture {{ pigment {{ rgb <0.7, 0.7, 0.7> }} finish {{ ambient 0.05 diffuse 0.7 specular 0 }} }} }}\n\
             #include \"grid.inc\"\n",
            -cz,
            -lz,
            fov_x.to_degrees(),
            -pz
        ),
    )?;
    eprintln!("wrote {n}x{n} spheres to {}", dir.display());
    Ok(())
}
