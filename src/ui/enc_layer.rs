//! The ENC's filled areas on the GPU (`shaders/enc_areas.wgsl`).
//!
//! A cell's areas are triangulated once per plane (`ui::chart::enc`); the triangles go to the
//! GPU once, as a vertex buffer of positions in the plane (metres) and an index buffer, and stay
//! there. What changes with the mariner's settings and the display's scale — each area's colour
//! token, or none where it is not shown — is a second vertex buffer of one token per vertex,
//! sent only when it changed. A frame sends the view (centre, scale, rotation) and the palette
//! of the time of day, a few hundred bytes, and draws each cell with one indexed draw.
//!
//! [`EncAreaResources`] lives in egui-wgpu's `callback_resources`, one set of buffers per
//! cell layer by its id.

use eframe::egui_wgpu::{self, wgpu};
use std::collections::HashMap;
use std::sync::Arc;

/// A token for an area not shown (the shader collapses its triangles).
pub const HIDDEN: u32 = u32::MAX;

#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct EncUniforms {
    pub rect_centre: [f32; 2],
    pub rect_min: [f32; 2],
    pub rect_size: [f32; 2],
    pub view_centre: [f32; 2],
    pub points_per_metre: f32,
    pub up_rad: f32,
    pub _pad: [f32; 2],
    /// The colour tokens' colours, as the target wants them (gamma or linear).
    pub palette: [[f32; 4]; 32],
}

/// A cell layer's triangles in the plane, built once per plane.
pub struct AreaMesh {
    /// Bumped for each new mesh, so the GPU's copy is replaced once.
    pub generation: u64,
    pub positions: Vec<[f32; 2]>,
    pub indices: Vec<u32>,
}

/// The colour token of each vertex, built when the areas' colours or visibility change.
pub struct AreaTokens {
    pub generation: u64,
    pub tokens: Vec<u32>,
}

struct LayerBuffers {
    /// Let go of when no frame has drawn it for a while (the cell was closed).
    last_drawn: std::time::Instant,
    mesh_generation: u64,
    tokens_generation: u64,
    positions: wgpu::Buffer,
    tokens: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

pub struct EncAreaResources {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    layers: HashMap<u64, LayerBuffers>,
    srgb_target: bool,
}

/// One cell layer's areas this frame.
pub struct EncAreaCallback {
    pub layer_id: u64,
    pub mesh: Arc<AreaMesh>,
    pub tokens: Arc<AreaTokens>,
    pub uniforms: EncUniforms,
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

impl EncAreaResources {
    pub fn install(rs: &egui_wgpu::RenderState) {
        let device = &rs.device;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("enc areas"),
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
        let pipeline = Self::pipeline(device, &layout, rs.target_format);
        rs.renderer.write().callback_resources.insert(EncAreaResources {
            pipeline,
            layout,
            layers: HashMap::new(),
            srgb_target: rs.target_format.is_srgb(),
        });
    }

    fn pipeline(device: &wgpu::Device, layout: &wgpu::BindGroupLayout, target_format: wgpu::TextureFormat) -> wgpu::RenderPipeline {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("enc_areas.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/enc_areas.wgsl").into()),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("enc areas"),
            bind_group_layouts: &[Some(layout)],
            immediate_size: 0,
        });
        let buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: 8,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &[wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x2,
                    offset: 0,
                    shader_location: 0,
                }],
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: 4,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &[wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Uint32,
                    offset: 0,
                    shader_location: 1,
                }],
            }),
        ];
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("enc areas"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                buffers: &buffers,
                compilation_options: Default::default(),
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target_format,
                    blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
                compilation_options: Default::default(),
            }),
            multiview_mask: None,
            cache: None,
        })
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
}

impl egui_wgpu::CallbackTrait for EncAreaCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _sd: &egui_wgpu::ScreenDescriptor,
        _enc: &mut wgpu::CommandEncoder,
        res: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(r) = res.get_mut::<EncAreaResources>() else {
            return Vec::new();
        };
        let mut uniforms = self.uniforms;
        if r.srgb_target {
            for c in &mut uniforms.palette {
                for k in 0..3 {
                    c[k] = srgb_to_linear(c[k]);
                }
            }
        }
        let stale = r.layers.get(&self.layer_id).is_none_or(|l| l.mesh_generation != self.mesh.generation);
        if stale {
            use wgpu::BufferUsages as U;
            let uniform_buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("enc uniforms"),
                size: std::mem::size_of::<EncUniforms>() as u64,
                usage: U::UNIFORM | U::COPY_DST,
                mapped_at_creation: false,
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("enc areas"),
                layout: &r.layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform_buffer.as_entire_binding(),
                }],
            });
            let layer = LayerBuffers {
                last_drawn: std::time::Instant::now(),
                mesh_generation: self.mesh.generation,
                tokens_generation: self.tokens.generation,
                positions: EncAreaResources::buffer(device, "enc positions", bytemuck::cast_slice(&self.mesh.positions), U::VERTEX),
                tokens: EncAreaResources::buffer(device, "enc tokens", bytemuck::cast_slice(&self.tokens.tokens), U::VERTEX),
                indices: EncAreaResources::buffer(device, "enc indices", bytemuck::cast_slice(&self.mesh.indices), U::INDEX),
                index_count: self.mesh.indices.len() as u32,
                uniforms: uniform_buffer,
                bind_group,
            };
            r.layers.insert(self.layer_id, layer);
        }
        r.layers.retain(|_, l| l.last_drawn.elapsed().as_secs_f64() < 30.0);
        let Some(layer) = r.layers.get_mut(&self.layer_id) else { return Vec::new() };
        layer.last_drawn = std::time::Instant::now();
        if layer.tokens_generation != self.tokens.generation && self.tokens.tokens.len() == self.mesh.positions.len() {
            queue.write_buffer(&layer.tokens, 0, bytemuck::cast_slice(&self.tokens.tokens));
            layer.tokens_generation = self.tokens.generation;
        }
        queue.write_buffer(&layer.uniforms, 0, bytemuck::bytes_of(&uniforms));
        Vec::new()
    }

    fn paint(&self, _info: egui::PaintCallbackInfo, pass: &mut wgpu::RenderPass<'static>, res: &egui_wgpu::CallbackResources) {
        let Some(r) = res.get::<EncAreaResources>() else { return };
        let Some(layer) = r.layers.get(&self.layer_id) else { return };
        if layer.index_count == 0 {
            return;
        }
        pass.set_pipeline(&r.pipeline);
        pass.set_bind_group(0, &layer.bind_group, &[]);
        pass.set_vertex_buffer(0, layer.positions.slice(..));
        pass.set_vertex_buffer(1, layer.tokens.slice(..));
        pass.set_index_buffer(layer.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..layer.index_count, 0, 0..1);
    }
}
