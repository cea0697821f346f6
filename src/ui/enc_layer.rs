//! The ENC's areas and lines on the GPU (`shaders/enc_areas.wgsl`, `shaders/enc_lines.wgsl`,
//! each after `shaders/enc_common.wgsl`).
//!
//! A cell's areas are triangulated once per plane (`ui::chart::enc`), and its lines (contours,
//! coastline, area limits, the safety contour) cut into one quadrangle a segment; both go to
//! the GPU once, as vertex buffers in the plane (metres) with index buffers, and stay there.
//! What changes with the mariner's settings and the display's scale — each feature's colour
//! token, its line's width and dash, or nothing where it is not shown — is a second vertex
//! buffer of one packed style per vertex, sent only when it changed. A frame sends the view
//! (centre, scale, rotation) and the palette of the time of day, a few hundred bytes, and draws
//! each cell with two indexed draws. A line keeps its width in screen points at every scale:
//! the shader pushes each vertex out from the segment by half the width, across the segment as
//! the screen shows it, and fades the outermost point for the edge's anti-aliasing.
//!
//! [`EncResources`] lives in egui-wgpu's `callback_resources`, one set of buffers per cell
//! layer and pass.

use eframe::egui_wgpu::{self, wgpu};
use std::collections::HashMap;
use std::sync::Arc;

/// A style for a feature not shown (the shaders collapse its triangles).
pub const HIDDEN: u32 = u32::MAX;

/// A line's packed style: colour token, width in quarter points, dash (0 solid, 1 dashed, 2
/// dotted).
pub fn line_style(token: u32, width_px: f32, dash: u32) -> u32 {
    let quarters = (width_px * 4.0).round().clamp(1.0, 255.0) as u32;
    (token & 0xff) | (quarters << 8) | ((dash & 3) << 16)
}

#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct EncUniforms {
    pub rect_centre_pt: [f32; 2],
    pub rect_min_pt: [f32; 2],
    pub rect_size_pt: [f32; 2],
    pub view_centre_m: [f32; 2],
    pub points_per_metre: f32,
    pub up_rad: f32,
    pub _pad: [f32; 2],
    /// The colour tokens' colours, as the target wants them (gamma or linear).
    pub palette: [[f32; 4]; 32],
}

/// Which of a cell's two meshes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Pass {
    /// Triangles of `[east, north]` per vertex.
    Areas,
    /// Segment quadrangles of `[east, north, normal east, normal north, side, along]`.
    Lines,
}

/// A cell layer's geometry in the plane, built once per plane.
pub struct GpuMesh {
    /// Bumped for each new mesh, so the GPU's copy is replaced once.
    pub generation: u64,
    /// The vertices as the pass lays them out.
    pub vertices: Vec<f32>,
    pub vertex_count: usize,
    pub indices: Vec<u32>,
}

/// The packed style of each vertex, built when the features' styles or visibility change.
pub struct VertexStyles {
    pub generation: u64,
    pub styles: Vec<u32>,
}

struct LayerBuffers {
    /// Let go of when no frame has drawn it for a while (the cell was closed).
    last_drawn: std::time::Instant,
    mesh_generation: u64,
    styles_generation: u64,
    vertices: wgpu::Buffer,
    styles: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

pub struct EncResources {
    areas: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    layers: HashMap<(u64, Pass), LayerBuffers>,
    srgb_target: bool,
}

/// One cell layer's areas or lines this frame.
pub struct EncCallback {
    pub layer_id: u64,
    pub pass: Pass,
    pub mesh: Arc<GpuMesh>,
    pub styles: Arc<VertexStyles>,
    pub uniforms: EncUniforms,
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

fn attribute(format: wgpu::VertexFormat, offset: u64, shader_location: u32) -> wgpu::VertexAttribute {
    wgpu::VertexAttribute {
        format,
        offset,
        shader_location,
    }
}

impl EncResources {
    pub fn install(rs: &egui_wgpu::RenderState) {
        let device = &rs.device;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("enc"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        use wgpu::VertexFormat::{Float32x2, Uint32};
        let areas = Self::pipeline(
            device,
            &layout,
            rs.target_format,
            (
                "enc_areas.wgsl",
                concat!(include_str!("../../shaders/enc_common.wgsl"), include_str!("../../shaders/enc_areas.wgsl")),
            ),
            (8, &[attribute(Float32x2, 0, 0)]),
            &[attribute(Uint32, 0, 1)],
        );
        let lines = Self::pipeline(
            device,
            &layout,
            rs.target_format,
            (
                "enc_lines.wgsl",
                concat!(include_str!("../../shaders/enc_common.wgsl"), include_str!("../../shaders/enc_lines.wgsl")),
            ),
            (24, &[attribute(Float32x2, 0, 0), attribute(Float32x2, 8, 1), attribute(Float32x2, 16, 2)]),
            &[attribute(Uint32, 0, 3)],
        );
        rs.renderer.write().callback_resources.insert(EncResources {
            areas,
            lines,
            layout,
            layers: HashMap::new(),
            srgb_target: rs.target_format.is_srgb(),
        });
    }

    /// A pipeline of two vertex buffers: the geometry (`stride`, its attributes) and one
    /// packed style per vertex.
    fn pipeline(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        target_format: wgpu::TextureFormat,
        (label, source): (&str, &str),
        (stride, geometry): (u64, &[wgpu::VertexAttribute]),
        style: &[wgpu::VertexAttribute],
    ) -> wgpu::RenderPipeline {
        let buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: stride,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: geometry,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: 4,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: style,
            }),
        ];
        crate::ui::radar_layer::overlay_pipeline(device, layout, target_format, (label, source), &buffers)
    }

    fn buffer(device: &wgpu::Device, label: &str, bytes: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
        use wgpu::util::DeviceExt;
        // an empty buffer cannot be bound; four bytes stand for none
        let contents: &[u8] = if bytes.is_empty() { &[0; 4] } else { bytes };
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: usage | wgpu::BufferUsages::COPY_DST,
        })
    }

    fn layer(&self, device: &wgpu::Device, cb: &EncCallback) -> LayerBuffers {
        use wgpu::BufferUsages as U;
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("enc uniforms"),
            size: std::mem::size_of::<EncUniforms>() as u64,
            usage: U::UNIFORM | U::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("enc"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            }],
        });
        LayerBuffers {
            last_drawn: std::time::Instant::now(),
            mesh_generation: cb.mesh.generation,
            styles_generation: cb.styles.generation,
            vertices: Self::buffer(device, "enc vertices", bytemuck::cast_slice(&cb.mesh.vertices), U::VERTEX),
            styles: Self::buffer(device, "enc styles", bytemuck::cast_slice(&cb.styles.styles), U::VERTEX),
            indices: Self::buffer(device, "enc indices", bytemuck::cast_slice(&cb.mesh.indices), U::INDEX),
            // a mesh whose styles do not fit it is not drawn, rather than read past its end
            index_count: if cb.styles.styles.len() == cb.mesh.vertex_count {
                cb.mesh.indices.len() as u32
            } else {
                0
            },
            uniforms,
            bind_group,
        }
    }
}

impl egui_wgpu::CallbackTrait for EncCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _sd: &egui_wgpu::ScreenDescriptor,
        _enc: &mut wgpu::CommandEncoder,
        res: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(r) = res.get_mut::<EncResources>() else {
            return Vec::new();
        };
        let mut uniforms = self.uniforms;
        if r.srgb_target {
            for c in &mut uniforms.palette {
                for k in c.iter_mut().take(3) {
                    *k = srgb_to_linear(*k);
                }
            }
        }
        let key = (self.layer_id, self.pass);
        r.layers.retain(|k, l| *k == key || l.last_drawn.elapsed().as_secs_f64() < 30.0);
        if r.layers.get(&key).is_none_or(|l| l.mesh_generation != self.mesh.generation) {
            let layer = r.layer(device, self);
            r.layers.insert(key, layer);
        }
        let Some(layer) = r.layers.get_mut(&key) else { return Vec::new() };
        layer.last_drawn = std::time::Instant::now();
        if layer.styles_generation != self.styles.generation {
            if self.styles.styles.len() == self.mesh.vertex_count {
                queue.write_buffer(&layer.styles, 0, bytemuck::cast_slice(&self.styles.styles));
                layer.index_count = self.mesh.indices.len() as u32;
            } else {
                // styles that do not fit the mesh: nothing drawn rather than the old styles
                layer.index_count = 0;
            }
            layer.styles_generation = self.styles.generation;
        }
        queue.write_buffer(&layer.uniforms, 0, bytemuck::bytes_of(&uniforms));
        Vec::new()
    }

    fn paint(&self, _info: egui::PaintCallbackInfo, pass: &mut wgpu::RenderPass<'static>, res: &egui_wgpu::CallbackResources) {
        let Some(r) = res.get::<EncResources>() else { return };
        let Some(layer) = r.layers.get(&(self.layer_id, self.pass)) else { return };
        if layer.index_count == 0 {
            return;
        }
        pass.set_pipeline(match self.pass {
            Pass::Areas => &r.areas,
            Pass::Lines => &r.lines,
        });
        pass.set_bind_group(0, &layer.bind_group, &[]);
        pass.set_vertex_buffer(0, layer.vertices.slice(..));
        pass.set_vertex_buffer(1, layer.styles.slice(..));
        pass.set_index_buffer(layer.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..layer.index_count, 0, 0..1);
    }
}
