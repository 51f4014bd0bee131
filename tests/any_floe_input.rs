//! Bad floes, meshes and load tables are refused before any work: exit status 2, a message
//! naming the key (and the file, line and item where there is one), and no summary.json.

mod common;

use common::floecrack;

const POLYGON: &str = "floe.shape=\"polygon\"";
const DELAUNAY: &str = "mesh.kind=\"delaunay\"";

/// Runs `floecrack run` with `sets` in a fresh folder holding `files`; returns stderr after
/// checking the exit status 2 and that no summary.json was written.
fn refused(files: &[(&str, &str)], sets: &[&str]) -> String {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("an input file");
    }
    let out = dir.path().join("out");
    let mut args: Vec<String> = vec!["run".into(), "--quiet".into(), "--out".into()];
    args.push(out.display().to_string());
    for s in sets {
        args.push("--set".into());
        args.push(s.replace("DIR", &dir.path().display().to_string()));
    }
    let r = floecrack(&args);
    let stderr = String::from_utf8_lossy(&r.stderr).to_string();
    assert_eq!(r.status.code(), Some(2), "{sets:?}: {stderr}");
    assert!(
        !out.join("summary.json").exists(),
        "{sets:?}: a summary was written"
    );
    stderr
}

fn assert_names(stderr: &str, parts: &[&str]) {
    for p in parts {
        assert!(stderr.contains(p), "`{p}` missing from: {stderr}");
    }
}

#[test]
fn bad_polygons_are_refused_naming_the_ring_and_edge() {
    // A bow tie: edges 0 and 2 cross.
    let e = refused(
        &[],
        &[
            POLYGON,
            DELAUNAY,
            "floe.outline=[[0,0],[100,100],[100,0],[0,100]]",
        ],
    );
    assert_names(&e, &["floe.outline", "intersects itself", "edges 0 and 2"]);
    let e = refused(
        &[],
        &[POLYGON, DELAUNAY, "floe.outline=[[0,0],[100,0],[0,0]]"],
    );
    assert_names(&e, &["floe.outline"]);
    let e = refused(
        &[],
        &[
            POLYGON,
            DELAUNAY,
            "floe.outline=[[0,0],[100,0],[100,100],[0,100]]",
            "floe.holes=[[[200,200],[210,200],[210,210]]]",
        ],
    );
    assert_names(&e, &["floe.holes[0]", "not inside the outline"]);
    // A polygon cannot take the structured mesh.
    let e = refused(&[], &[POLYGON, "floe.outline=[[0,0],[100,0],[100,100]]"]);
    assert_names(&e, &["mesh.kind", "delaunay"]);
    // A GeoJSON file that is not a polygon.
    let e = refused(
        &[(
            "floe.geojson",
            "{\"type\": \"Point\", \"coordinates\": [0, 0]}",
        )],
        &[DELAUNAY, "floe.file=\"DIR/floe.geojson\""],
    );
    assert_names(&e, &["floe.file", "floe.geojson"]);
}

#[test]
fn bad_loads_are_refused_naming_the_entry() {
    let square = [
        POLYGON,
        DELAUNAY,
        "floe.outline=[[0,0],[100,0],[100,100],[0,100]]",
    ];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v = square.to_vec();
        v.extend_from_slice(extra);
        v
    };
    let e = refused(
        &[],
        &with(&[
            "boundary.support=\"free\"",
            "loads=[{kind=\"traction\",patch=\"north\",traction=[1,0]}]",
        ]),
    );
    assert_names(
        &e,
        &[
            "loads[0].patch",
            "no boundary patch is called `north`",
            "edge-0",
        ],
    );
    let e = refused(
        &[],
        &with(&[
            "boundary.support=\"free\"",
            "loads=[{kind=\"force\",at=[50,300],force=[1,0],width=5}]",
        ]),
    );
    assert_names(&e, &["loads[0].at", "from the floe's boundary"]);
    let e = refused(
        &[],
        &with(&[
            "boundary.support=\"free\"",
            "loads=[{kind=\"traction\",patch=\"edge-0\",traction=[1,0],ux=1}]",
        ]),
    );
    assert_names(&e, &["loads[0].ux", "does not apply"]);
    let e = refused(
        &[],
        &with(&[
            "boundary.support=\"free\"",
            "loads=[{kind=\"displacement\",patch=\"edge-0\",ux=0}]",
        ]),
    );
    assert_names(&e, &["boundary.support", "displacement load"]);
    let e = refused(
        &[],
        &with(&["loads=[{kind=\"traction\",patch=\"edge-0\",traction=[1,0]}]"]),
    );
    assert_names(&e, &["boundary.support", "nothing holds the floe"]);
    // A contacts file with a bad number names the file, line and column.
    let e = refused(
        &[(
            "contacts.csv",
            "other_id,Fx,Fy,px,py,torque,overlap\n1,2,3,0,50,0,0\n2,x,3,100,50,0,0\n",
        )],
        &with(&[
            "boundary.support=\"free\"",
            "loads=[{kind=\"contacts\",file=\"DIR/contacts.csv\"}]",
        ]),
    );
    assert_names(&e, &["contacts.csv", "line 3, column 2 (Fx)", "`x`"]);
    let e = refused(
        &[("contacts.csv", "1,2,3,0,50,0\n")],
        &with(&[
            "boundary.support=\"free\"",
            "loads=[{kind=\"contacts\",file=\"DIR/contacts.csv\"}]",
        ]),
    );
    assert_names(&e, &["line 1", "6 columns"]);
}

#[test]
fn bad_meshes_and_grids_are_refused_naming_the_file() {
    // A Gmsh file with a quadrangle.
    let msh = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n1 0 0 0 1 1 0 0 0\n$EndEntities\n$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n$EndNodes\n$Elements\n1 1 1 1\n2 1 3 1\n1 1 2 3 4\n$EndElements\n";
    let e = refused(
        &[("quad.msh", msh)],
        &["mesh.kind=\"gmsh\"", "mesh.file=\"DIR/quad.msh\""],
    );
    assert_names(&e, &["mesh.file", "quad.msh"]);
    let e = refused(&[], &["thickness.kind=\"grid\""]);
    assert_names(&e, &["thickness.file"]);
    let e = refused(
        &[(
            "h.csv",
            "x,y,h\n0,0,1\n1000,0,1\n0,1000,oops\n1000,1000,1\n",
        )],
        &["thickness.kind=\"grid\"", "thickness.file=\"DIR/h.csv\""],
    );
    assert_names(&e, &["thickness.file", "h.csv", "line 4"]);
}

#[test]
fn bad_nodal_thickness_files_are_refused_naming_the_file_line_and_value() {
    // The 2 × 2 structured mesh has 9 nodes.
    let nodal = |text: &str| {
        refused(
            &[("h.csv", text)],
            &[
                "mesh.nx=2",
                "mesh.ny=2",
                "thickness.kind=\"nodal\"",
                "thickness.file=\"DIR/h.csv\"",
            ],
        )
    };
    let e = nodal("1\n1\n# a comment\noops\n1\n1\n1\n1\n1\n1\n");
    assert_names(
        &e,
        &["thickness.file", "h.csv line 4", "`oops` is not a number"],
    );
    let e = nodal("1\n1\n1\n-0.5\n1\n1\n1\n1\n1\n");
    assert_names(&e, &["h.csv line 4", "-0.5 m of node 3", "not a positive"]);
    let e = nodal("1\nNaN\n1\n1\n1\n1\n1\n1\n1\n");
    assert_names(&e, &["h.csv line 2", "NaN"]);
    let e = nodal("1\n1\n1\n1\n1\n1\n1\n1\n");
    assert_names(
        &e,
        &[
            "thickness.file",
            "h.csv",
            "8 nodal thickness values for the 9 nodes",
        ],
    );
    let e = nodal("1\n1\n1\n1\n1\n1\n1\n1\n1\n\n2\n");
    assert_names(
        &e,
        &["h.csv line 11", "value 10 is one too many", "9 nodes"],
    );
    // A setting that does not apply is a warning, not an error.
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("h.csv"), "1\n".repeat(9)).expect("an input file");
    let set = format!(
        "thickness.file={:?}",
        dir.path().join("h.csv").display().to_string()
    );
    let args = [
        "run",
        "--quiet",
        "--fields",
        "none",
        "--out",
        "out",
        "--set",
        "mesh.nx=2",
        "--set",
        "mesh.ny=2",
        "--set",
        "thickness.kind=\"nodal\"",
        "--set",
        &set,
        "--set",
        "thickness.sampling=\"quadrature\"",
        "--set",
        "loading.kind=\"tension\"",
    ];
    let r = common::floecrack_in(dir.path(), args);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    assert_names(&stderr, &["`thickness.sampling` has no effect"]);
    // Without a file, and on a mesh whose nodes are made by the run.
    let e = refused(&[], &["thickness.kind=\"nodal\""]);
    assert_names(&e, &["thickness.file", "needs `file`"]);
    let e = refused(
        &[("h.csv", "1\n")],
        &[
            DELAUNAY,
            "thickness.kind=\"nodal\"",
            "thickness.file=\"DIR/h.csv\"",
        ],
    );
    assert_names(&e, &["thickness.kind", "mesh.kind = \"delaunay\"", "grid"]);
}

#[test]
fn a_grid_that_misses_part_of_the_floe_is_refused() {
    // The grid covers [0, 500] of the 1 km floe.
    let e = refused(
        &[("h.csv", "0,0,1\n500,0,1\n0,1000,1\n500,1000,1\n")],
        &[
            "mesh.nx=10",
            "mesh.ny=10",
            "thickness.kind=\"grid\"",
            "thickness.file=\"DIR/h.csv\"",
        ],
    );
    assert_names(&e, &["thickness grid has no value", "600"]);
}
