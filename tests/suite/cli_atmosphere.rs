//! End-to-end runs of `skyfleet atmosphere`: CSV and JSON output checked against the
//! SPEC_NOTES §5.1 (ISA) and §5.10 (airspeeds) tables, and the input errors (exit code 2,
//! exactly one line on stderr starting with "error:").
//!
//! Values are compared at the tables' 9 significant figures (half a unit in the ninth
//! digit); the CSV prints f64 with Rust's shortest round-trip Display, so nothing is lost.

use std::collections::BTreeMap;

use crate::common;
use common::{sig9, skyfleet};

/// Runs a command that must succeed and returns its stdout.
fn success(args: &[&str]) -> String {
    let out = skyfleet(args);
    assert!(out.status.success(), "skyfleet {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "unexpected stderr: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// CSV text → header and rows as column-name maps (every cell must parse as f64).
fn parse_csv(text: &str) -> (Vec<String>, Vec<BTreeMap<String, f64>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().expect("header line").split(',').map(str::to_string).collect();
    let rows = lines
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(cells.len(), header.len(), "row {line:?} has {} cells for {} columns", cells.len(), header.len());
            header
                .iter()
                .zip(cells)
                .map(|(name, cell)| (name.clone(), cell.parse::<f64>().unwrap_or_else(|_| panic!("{name}: {cell:?} is not a number"))))
                .collect()
        })
        .collect();
    (header, rows)
}

const ATMOSPHERE_HEADER: [&str; 10] = ["h_m", "H_m", "T_K", "P_Pa", "rho_kgm3", "a_mps", "delta", "theta", "sigma", "g_invsq_mps2"];
const AIRSPEED_HEADER: [&str; 8] = ["mach", "tas_mps", "eas_mps", "cas_mps", "qbar_Pa", "qc_Pa", "p_stag_Pa", "T_stag_K"];

/// §5.1 rows in the CLI's column order: (h, H, T, P, ρ, a, δ, θ, σ, g(h)).
const ISA: [[f64; 10]; 4] = [
    [0.0, 0.0, 288.15, 101325.0, 1.22500002, 340.293988, 1.0, 1.0, 1.0, 9.80665],
    [5003.93591, 5000.0, 255.65, 54019.8882, 0.736115547, 320.529394, 0.533134845, 0.887211522, 0.600910642, 9.79122896],
    [11019.0678, 11000.0, 216.65, 22632.0401, 0.363917648, 295.069494, 0.223360869, 0.751865348, 0.297075627, 9.77273973],
    [20063.1237, 20000.0, 216.65, 5474.86772, 0.0880345288, 295.069494, 0.0540327434, 0.751865348, 0.0718649204, 9.74503865],
];

#[track_caller]
fn check_isa_row(row: &BTreeMap<String, f64>, expected: &[f64; 10]) {
    for (name, value) in ATMOSPHERE_HEADER.iter().zip(expected) {
        sig9(row[*name], *value, &format!("H = {}: {name}", expected[1]));
    }
}

#[test]
fn csv_geopotential_with_mach() {
    let text = success(&["atmosphere", "--altitude", "0,5000,11000,20000", "--geopotential", "--mach", "0.3", "--format", "csv"]);
    let (header, rows) = parse_csv(&text);
    let expected_header: Vec<&str> = ATMOSPHERE_HEADER.iter().chain(AIRSPEED_HEADER.iter()).copied().collect();
    assert_eq!(header, expected_header);
    assert_eq!(rows.len(), 4);
    for (row, isa) in rows.iter().zip(&ISA) {
        check_isa_row(row, isa);
        assert_eq!(row["mach"], 0.3);
        // TAS = M a; EAS = TAS √σ; T′ = T (1 + 0.2 M²), from the row's own (SPEC-checked)
        // a and σ: the printed a would add 0.3·5e-7 of rounding, more than the 9th digit.
        let tas = 0.3 * row["a_mps"];
        assert!((row["tas_mps"] - tas).abs() <= 1e-15 * tas, "tas = M a");
        let eas = tas * row["sigma"].sqrt();
        assert!((row["eas_mps"] - eas).abs() <= 1e-15 * eas, "eas = tas sqrt(sigma)");
        assert!((row["T_stag_K"] - isa[2] * 1.018).abs() <= 1e-12 * isa[2], "T_stag");
        assert!((row["qbar_Pa"] - 0.5 * row["rho_kgm3"] * row["tas_mps"].powi(2)).abs() <= 1e-12 * row["qbar_Pa"]);
        assert!((row["p_stag_Pa"] - row["P_Pa"] - row["qc_Pa"]).abs() <= 1e-9 * row["p_stag_Pa"], "P' = P + Qc");
        assert!(row["cas_mps"] >= row["eas_mps"] - 1e-9, "CAS >= EAS");
    }
    // §5.10 row H 0, M 0.3.
    let sea = &rows[0];
    for (name, value) in [
        ("tas_mps", 102.088196),
        ("eas_mps", 102.088196),
        ("cas_mps", 102.088196),
        ("p_stag_Pa", 107853.399),
        ("qc_Pa", 6528.39874),
        ("T_stag_K", 293.3367),
    ] {
        sig9(sea[name], value, &format!("H 0 M 0.3: {name}"));
    }
}

#[test]
fn csv_airspeed_table_rows() {
    let text = success(&[
        "atmosphere",
        "--altitude",
        "0,5000,10000,11000,20000",
        "--geopotential",
        "--mach",
        "0.3,0.6,0.8,0.85",
        "--format",
        "csv",
    ]);
    let (_, rows) = parse_csv(&text);
    assert_eq!(rows.len(), 5 * 4, "one row per altitude and Mach");
    // §5.10: (H, M, TAS, EAS, CAS, P′, Qc, T′)
    let table = [
        [0.0, 0.3, 102.088196, 102.088196, 102.088196, 107853.399, 6528.39874, 293.3367],
        [0.0, 0.8, 272.23519, 272.23519, 272.23519, 154453.751, 53128.7515, 325.0332],
        [5000.0, 0.6, 192.317637, 149.081605, 152.055901, 68902.5714, 14882.6832, 274.0568],
        [10000.0, 0.8, 239.570532, 139.054748, 146.98497, 40297.8223, 13861.5797, 251.7132],
        [11000.0, 0.85, 250.809069, 136.702592, 145.988064, 36297.6905, 13665.6504, 247.955925],
        [20000.0, 0.85, 250.809069, 67.2359757, 73.0446937, 8780.69557, 3305.82785, 247.955925],
    ];
    for [big_h, mach, tas, eas, cas, p_stag, qc, t_stag] in table {
        let row = rows
            .iter()
            .find(|r| r["H_m"] == big_h && r["mach"] == mach)
            .unwrap_or_else(|| panic!("no row for H {big_h} M {mach}"));
        let label = |s: &str| format!("H {big_h} M {mach}: {s}");
        sig9(row["tas_mps"], tas, &label("tas"));
        sig9(row["eas_mps"], eas, &label("eas"));
        sig9(row["cas_mps"], cas, &label("cas"));
        sig9(row["p_stag_Pa"], p_stag, &label("P'"));
        sig9(row["qc_Pa"], qc, &label("Qc"));
        assert!((row["T_stag_K"] - t_stag).abs() <= 1e-12 * t_stag, "{}", label("T'"));
    }
}

#[test]
fn geometric_altitude_and_derived_tropopause() {
    // Default altitudes are geometric: h = 5000 gives H = 4996.07027 (§5.1).
    let (header, rows) = parse_csv(&success(&["atmosphere", "--altitude", "5000", "--format", "csv"]));
    assert_eq!(header, ATMOSPHERE_HEADER.to_vec(), "no airspeed columns without --mach");
    let row = &rows[0];
    assert_eq!(row["h_m"], 5000.0);
    for (name, value) in [
        ("H_m", 4996.07027),
        ("T_K", 255.675543),
        ("P_Pa", 54048.2622),
        ("rho_kgm3", 0.736428613),
        ("a_mps", 320.545407),
        ("delta", 0.533414875),
        ("theta", 0.887300167),
        ("sigma", 0.601166206),
        ("g_invsq_mps2", 9.79124108),
    ] {
        sig9(row[name], value, &format!("h 5000: {name}"));
    }
    // --tropopause derived: the continuous option of §5.1.
    let args = ["atmosphere", "--altitude", "15000,20000", "--geopotential", "--tropopause", "derived", "--format", "csv"];
    let (_, rows) = parse_csv(&success(&args));
    let expected = [[12044.5528, 0.193673452, 0.118870494, 0.158100775], [5474.87742, 0.0880346848, 0.0540328391, 0.0718650477]];
    for (row, [p, rho, delta, sigma]) in rows.iter().zip(expected) {
        sig9(row["P_Pa"], p, "derived P");
        sig9(row["rho_kgm3"], rho, "derived rho");
        sig9(row["delta"], delta, "derived delta");
        sig9(row["sigma"], sigma, "derived sigma");
    }
}

#[test]
fn json_format_parses() {
    let text = success(&["atmosphere", "--altitude", "0,5000,11000,20000", "--geopotential", "--mach", "0.3", "--format", "json"]);
    let value: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    let rows = value.as_array().expect("an array of rows");
    assert_eq!(rows.len(), 4);
    for (row, isa) in rows.iter().zip(&ISA) {
        let object = row.as_object().expect("each row is an object");
        assert_eq!(object.len(), ATMOSPHERE_HEADER.len() + AIRSPEED_HEADER.len());
        let get = |name: &str| object[name].as_f64().unwrap_or_else(|| panic!("{name} is not a number"));
        for (name, value) in ATMOSPHERE_HEADER.iter().zip(isa) {
            sig9(get(name), *value, &format!("json H = {}: {name}", isa[1]));
        }
        assert_eq!(get("mach"), 0.3);
    }
    // JSON and CSV carry the same numbers. (serde_json's default float parser, without the
    // `float_roundtrip` feature, may be 1 ulp off the shortest representation it printed,
    // e.g. "255.64999999999998" reads back as 255.65, hence 4e-16 relative, not equality.)
    let csv = success(&["atmosphere", "--altitude", "0,5000,11000,20000", "--geopotential", "--mach", "0.3", "--format", "csv"]);
    let (_, csv_rows) = parse_csv(&csv);
    for (json_row, csv_row) in rows.iter().zip(&csv_rows) {
        for (name, value) in csv_row {
            let json = json_row[name].as_f64().unwrap();
            assert!((json - value).abs() <= 4e-16 * value.abs(), "{name}: json {json} csv {value}");
        }
    }
}

#[test]
fn table_format_prints_every_altitude() {
    let text = success(&["atmosphere", "--altitude", "0,5000", "--geopotential"]);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "header and two rows: {text}");
    assert!(lines[0].split_whitespace().eq(ATMOSPHERE_HEADER.iter().copied()));
    assert!(lines[2].contains("54019.8882"), "nine significant figures in the table: {}", lines[2]);
}

/// Input errors: exit code 2, nothing on stdout, exactly one stderr line starting "error:".
#[track_caller]
fn assert_input_error(args: &[&str], mentions: &str) {
    let out = skyfleet(args);
    assert_eq!(out.status.code(), Some(2), "skyfleet {args:?}: exit status {:?}", out.status);
    let stderr = String::from_utf8(out.stderr).unwrap();
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "skyfleet {args:?}: stderr must be one line, got {stderr:?}");
    assert!(lines[0].starts_with("error:"), "skyfleet {args:?}: {stderr:?}");
    assert!(lines[0].contains(mentions), "skyfleet {args:?}: {:?} should mention {mentions:?}", lines[0]);
    assert!(out.stdout.is_empty(), "skyfleet {args:?}: stdout must be empty on error");
}

#[test]
fn input_errors() {
    assert_input_error(&["atmosphere", "--altitude", "25000"], "25000");
    assert_input_error(&["atmosphere", "--altitude", "25000", "--geopotential"], "25000");
    // Negative altitude as `--altitude=-1` (with a space, clap reads "-1" as an unknown flag;
    // see the note in the report).
    assert_input_error(&["atmosphere", "--altitude=-1"], "-1");
    assert_input_error(&["atmosphere", "--altitude=0,-1", "--geopotential"], "-1");
    assert_input_error(&["atmosphere", "--altitude", "abc"], "abc");
    assert_input_error(&["atmosphere", "--altitude", "0,5000", "--mach", "1.0"], "--mach");
    assert_input_error(&["atmosphere", "--mach", "0.3,abc"], "abc");
    // Just inside the limits is fine: H = 20 000 m exactly and h = 0.
    success(&["atmosphere", "--altitude", "20000", "--geopotential"]);
    success(&["atmosphere", "--altitude", "0", "--mach", "0"]);
}
