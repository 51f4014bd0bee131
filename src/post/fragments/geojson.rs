//! The fragments and cracks as GeoJSON (RFC 7946).

use super::Fragments;

/// The GeoJSON FeatureCollection of `fragments` (RFC 7946): one Polygon per fragment, rings
/// closed and the outer one counter-clockwise, with its figures as properties (and `parent`,
/// when given, e.g. the floe's identity), then one LineString per crack.
pub fn geojson(fragments: &Fragments, parent: Option<&serde_json::Value>) -> serde_json::Value {
    use serde_json::{Value, json};
    let total: f64 = fragments.pieces.iter().map(|f| f.area).sum();
    let mut features = Vec::new();
    for (index, f) in fragments.pieces.iter().enumerate() {
        let rings: Vec<Value> = f
            .rings
            .iter()
            .map(|ring| {
                let mut closed: Vec<Value> = ring.iter().map(|p| json!(p)).collect();
                closed.push(json!(ring[0]));
                Value::Array(closed)
            })
            .collect();
        let mut properties = json!({
            "index": index,
            "area": f.area,
            "perimeter": f.perimeter,
            "centroid": f.centroid,
            "ixx": f.ixx,
            "iyy": f.iyy,
            "ixy": f.ixy,
            "mean_thickness": f.mean_thickness,
            "min_thickness": f.min_thickness,
            "mass": f.mass,
            "area_fraction": f.area / total,
        });
        if let Some(parent) = parent {
            properties["parent"] = parent.clone();
        }
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "Polygon", "coordinates": rings },
            "properties": properties,
        }));
    }
    for c in &fragments.cracks {
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "LineString", "coordinates": c.points },
            "properties": {
                "length": c.length,
                "spans": c.spans,
                "orientation_deg": c.orientation_deg,
                "fragments": c.fragments,
            },
        }));
    }
    json!({ "type": "FeatureCollection", "features": features })
}
