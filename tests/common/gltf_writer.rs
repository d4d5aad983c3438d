//! A small glTF 2.0 writer for tests: accessors over one binary buffer, a JSON document the
//! test fills in (nodes, meshes, materials, animations), written as `.gltf` with the buffer in
//! a base64 data URI or an external `.bin`, or as a `.glb`.

use base64::Engine as _;
use serde_json::{Value, json};

pub struct GltfWriter {
    pub bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    /// The document without `buffers`, `bufferViews` and `accessors` (added when written).
    pub doc: Value,
}

impl Default for GltfWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl GltfWriter {
    pub fn new() -> Self {
        GltfWriter {
            bin: Vec::new(),
            views: Vec::new(),
            accessors: Vec::new(),
            doc: json!({ "asset": { "version": "2.0" } }),
        }
    }

    fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views
            .push(json!({ "buffer": 0, "byteOffset": offset, "byteLength": bytes.len() }));
        self.views.len() - 1
    }

    /// An accessor of floats, `type_` "SCALAR", "VEC2", "VEC3" or "VEC4".
    pub fn floats(&mut self, data: &[f32], type_: &str) -> usize {
        let n = match type_ {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            _ => panic!("type {type_}"),
        };
        let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        let mut a = json!({
            "bufferView": view, "componentType": 5126, "count": data.len() / n, "type": type_
        });
        if type_ == "VEC3" && !data.is_empty() {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for c in data.chunks(3) {
                for i in 0..3 {
                    lo[i] = lo[i].min(c[i]);
                    hi[i] = hi[i].max(c[i]);
                }
            }
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        if type_ == "SCALAR" && !data.is_empty() {
            let lo = data.iter().cloned().fold(f32::INFINITY, f32::min);
            let hi = data.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
            a["min"] = json!([lo]);
            a["max"] = json!([hi]);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// An accessor of unsigned short indices.
    pub fn indices(&mut self, data: &[u16]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessors.push(json!({
            "bufferView": view, "componentType": 5123, "count": data.len(), "type": "SCALAR"
        }));
        self.accessors.len() - 1
    }

    /// A mesh of one triangle primitive; returns its index.
    pub fn mesh(
        &mut self,
        positions: &[[f32; 3]],
        triangles: &[[u16; 3]],
        material: Option<usize>,
    ) -> usize {
        let flat: Vec<f32> = positions.iter().flatten().copied().collect();
        let pos = self.floats(&flat, "VEC3");
        let idx: Vec<u16> = triangles.iter().flatten().copied().collect();
        let ind = self.indices(&idx);
        let mut prim = json!({ "attributes": { "POSITION": pos }, "indices": ind });
        if let Some(m) = material {
            prim["material"] = json!(m);
        }
        self.push("meshes", json!({ "primitives": [prim] }))
    }

    /// Appends `value` to the document's array `key`; returns its index.
    pub fn push(&mut self, key: &str, value: Value) -> usize {
        let arr = self.doc[key].as_array_mut().map(|a| a.len());
        match arr {
            Some(n) => {
                self.doc[key].as_array_mut().unwrap().push(value);
                n
            }
            None => {
                self.doc[key] = json!([value]);
                0
            }
        }
    }

    fn document(&self, uri: Option<String>) -> Value {
        let mut d = self.doc.clone();
        let mut buffer = json!({ "byteLength": self.bin.len() });
        if let Some(u) = uri {
            buffer["uri"] = json!(u);
        }
        d["buffers"] = json!([buffer]);
        d["bufferViews"] = json!(self.views);
        d["accessors"] = json!(self.accessors);
        d
    }

    /// The `.gltf` JSON with the buffer in a base64 data URI.
    pub fn gltf_embedded(&self) -> String {
        let data = base64::engine::general_purpose::STANDARD.encode(&self.bin);
        self.document(Some(format!("data:application/octet-stream;base64,{data}")))
            .to_string()
    }

    /// The `.gltf` JSON naming an external buffer file `bin_name`, and that file's bytes.
    pub fn gltf_external(&self, bin_name: &str) -> (String, Vec<u8>) {
        (
            self.document(Some(bin_name.to_owned())).to_string(),
            self.bin.clone(),
        )
    }

    /// The `.glb` bytes.
    pub fn glb(&self) -> Vec<u8> {
        let mut json = self.document(None).to_string().into_bytes();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }
}
