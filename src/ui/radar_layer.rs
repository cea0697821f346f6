//! The GPU radar layer: the engine's polar image drawn by `shaders/ppi.wgsl`.
//!
//! [`PpiResources`] (pipeline, echo texture `cells × spokes` R8, row-time texture R32F,
//! uniforms) is built once from the wgpu render state and kept in egui-wgpu's
//! `callback_resources`. Each frame the app adds one [`PpiCallback`] carrying only the rows
//! written since the last upload that actually reached the GPU ([`RadarUploads`]); `prepare`
//! writes those rows with `queue.write_texture` — the echo texture is never re-uploaded whole
//! unless the image was cleared — and `paint` binds and draws one triangle. The echo trails'
//! grid (`core::radar::trails`, R16Uint `TRAIL_CELLS²`, the last second an echo was seen) goes
//! up the same way, by the rows that changed.

use crate::core::radar::PolarImage;
use crate::core::radar::trails::{EchoTrails, TRAIL_CELLS};
use crate::core::sensors::UtcTime;
use eframe::egui_wgpu::{self, wgpu};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PpiUniforms {
    pub rect_min: [f32; 2],
    pub rect_size: [f32; 2],
    pub antenna: [f32; 2],
    pub metres_per_point: f32,
    pub range_m: f32,
    pub now_s: f32,
    pub afterglow_s: f32,
    /// Cells back the rain differentiator looks (0: off), display side.
    pub rain_cells: f32,
    pub spokes: f32,
    pub cells: f32,
    pub max_age_s: f32,
    /// The frame bearing at the top of the screen, radians (head up, course up).
    pub up_rad: f32,
    pub _pad: f32,
    pub colour: [f32; 4],
    /// The echo trails' grid centre from the antenna, metres (east, north).
    pub trail_offset: [f32; 2],
    pub trail_cell_m: f32,
    pub trail_cells: f32,
    /// Seconds since the trails' epoch.
    pub trail_now_s: f32,
    /// How long trails last, seconds: 0 off, very large continuous.
    pub trail_span_s: f32,
    pub _pad2: [f32; 2],
}

/// Rows of the polar image on their way to the GPU.
pub struct RowRun {
    pub first_row: u32,
    pub rows: u32,
    pub data: Vec<u8>,
}

/// Tracks what reached the GPU, so rows are sent once and not lost if a frame is skipped.
#[derive(Clone, Default)]
pub struct RadarUploads {
    uploaded_serial: Arc<AtomicU64>,
    /// Serial of the echo trails' grid last written to its texture.
    trails_uploaded: Arc<AtomicU64>,
    epoch: Option<UtcTime>,
    /// The texture's size, spokes × cells.
    size: (u32, u32),
}

impl RadarUploads {
    /// For a texture of `spokes` × `cells` (as [`PpiResources::install`] made it).
    pub fn new(spokes: u32, cells: u32) -> Self {
        RadarUploads {
            size: (spokes, cells),
            ..Default::default()
        }
    }

    /// The texture's size, spokes × cells.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Serial of the image content last written to the texture.
    pub fn uploaded_serial(&self) -> u64 {
        self.uploaded_serial.load(Ordering::Acquire)
    }

    /// Builds this frame's callback for `image` drawn over `thresholds` (one per range cell), and
    /// the trails' changed rows when they are shown.
    pub fn callback(&mut self, image: &PolarImage, mut uniforms: PpiUniforms, now: UtcTime, trails: Option<&EchoTrails>, thresholds: &[u8]) -> PpiCallback {
        let epoch = *self.epoch.get_or_insert(now);
        let since = self.uploaded_serial();
        let since = if since > image.serial { 0 } else { since };
        let runs = image
            .rows_written_since(since)
            .into_iter()
            .map(|(first, count)| RowRun {
                first_row: first as u32,
                rows: count as u32,
                data: image.data[first * image.cells..(first + count) * image.cells].to_vec(),
            })
            .collect();
        let row_times = image
            .row_time
            .iter()
            .map(|t| if t.0 == i64::MIN { -1e9 } else { t.seconds_since(epoch) as f32 })
            .collect();
        uniforms.now_s = now.seconds_since(epoch) as f32;
        uniforms.spokes = image.spokes as f32;
        uniforms.cells = image.cells as f32;
        let trail_runs = trails.map_or_else(Vec::new, |t| {
            let since = self.trails_uploaded.load(Ordering::Acquire);
            let since = if since > t.serial { 0 } else { since };
            uniforms.trail_cell_m = t.cell_m as f32;
            uniforms.trail_cells = t.cells as f32;
            uniforms.trail_now_s = t.seconds(now) as f32;
            t.rows_changed_since(since)
                .into_iter()
                .map(|(first, count)| RowRun {
                    first_row: first as u32,
                    rows: count as u32,
                    data: bytemuck::cast_slice(&t.seen[first * t.cells..(first + count) * t.cells]).to_vec(),
                })
                .collect()
        });
        if trails.is_none() {
            uniforms.trail_span_s = 0.0;
        }
        let mut thresholds = thresholds.to_vec();
        thresholds.resize(image.cells, crate::core::radar::controls::DISPLAY_THRESHOLD as u8);
        PpiCallback {
            uniforms,
            runs,
            thresholds,
            trail_runs,
            trail_serial: trails.map(|t| t.serial),
            trails_uploaded: self.trails_uploaded.clone(),
            row_times,
            spokes: image.spokes as u32,
            cells: image.cells as u32,
            serial: image.serial,
            uploaded: self.uploaded_serial.clone(),
        }
    }
}

pub struct PpiCallback {
    uniforms: PpiUniforms,
    runs: Vec<RowRun>,
    thresholds: Vec<u8>,
    trail_runs: Vec<RowRun>,
    trail_serial: Option<u64>,
    trails_uploaded: Arc<AtomicU64>,
    row_times: Vec<f32>,
    spokes: u32,
    cells: u32,
    serial: u64,
    uploaded: Arc<AtomicU64>,
}

pub struct PpiResources {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform_buffer: wgpu::Buffer,
    echo: wgpu::Texture,
    age: wgpu::Texture,
    thresholds: wgpu::Texture,
    trails: wgpu::Texture,
    bind_group: wgpu::BindGroup,
    spokes: u32,
    cells: u32,
}

impl PpiResources {
    fn textures(device: &wgpu::Device, spokes: u32, cells: u32) -> (wgpu::Texture, wgpu::Texture, wgpu::Texture) {
        let mk = |label, w, h, format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        };
        (
            mk("radar echo", cells, spokes, wgpu::TextureFormat::R8Unorm),
            mk("radar row time", spokes, 1, wgpu::TextureFormat::R32Float),
            mk("radar threshold per cell", cells, 1, wgpu::TextureFormat::R8Unorm),
        )
    }

    /// The trails' grid: 1 + the last second an echo was seen, per cell.
    fn trail_texture(device: &wgpu::Device) -> wgpu::Texture {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some("radar echo trails"),
            size: wgpu::Extent3d {
                width: TRAIL_CELLS as u32,
                height: TRAIL_CELLS as u32,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R16Uint,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        })
    }

    fn bind(device: &wgpu::Device, layout: &wgpu::BindGroupLayout, ub: &wgpu::Buffer, [echo, age, thresholds, trails]: [&wgpu::Texture; 4]) -> wgpu::BindGroup {
        let ev = echo.create_view(&wgpu::TextureViewDescriptor::default());
        let av = age.create_view(&wgpu::TextureViewDescriptor::default());
        let tv = trails.create_view(&wgpu::TextureViewDescriptor::default());
        let hv = thresholds.create_view(&wgpu::TextureViewDescriptor::default());
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ppi"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: ub.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&ev),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&av),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&tv),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&hv),
                },
            ],
        })
    }

    /// The bind group layout: the uniforms, the echo texture, the row-age texture, the trails.
    fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
        let tex_entry = |binding, sample_type| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type,
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ppi"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                tex_entry(1, wgpu::TextureSampleType::Float { filterable: false }),
                tex_entry(2, wgpu::TextureSampleType::Float { filterable: false }),
                tex_entry(3, wgpu::TextureSampleType::Uint),
                tex_entry(4, wgpu::TextureSampleType::Float { filterable: false }),
            ],
        })
    }

    /// The PPI's render pipeline (`shaders/ppi.wgsl`), premultiplied-alpha blended over the chart.
    fn pipeline(device: &wgpu::Device, layout: &wgpu::BindGroupLayout, target_format: wgpu::TextureFormat) -> wgpu::RenderPipeline {
        overlay_pipeline(device, layout, target_format, ("ppi.wgsl", include_str!("../../shaders/ppi.wgsl")), &[])
    }

    /// Builds the pipeline and inserts the resources into the renderer.
    pub fn install(rs: &egui_wgpu::RenderState, spokes: u32, cells: u32) {
        let device = &rs.device;
        let layout = Self::bind_group_layout(device);
        let pipeline = Self::pipeline(device, &layout, rs.target_format);
        let uniform_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ppi uniforms"),
            size: std::mem::size_of::<PpiUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let (echo, age, thresholds) = Self::textures(device, spokes, cells);
        let trails = Self::trail_texture(device);
        let bind_group = Self::bind(device, &layout, &uniform_buffer, [&echo, &age, &thresholds, &trails]);
        rs.renderer.write().callback_resources.insert(PpiResources {
            pipeline,
            layout,
            uniform_buffer,
            echo,
            age,
            thresholds,
            trails,
            bind_group,
            spokes,
            cells,
        });
    }
}

/// A pipeline of the display's own layers (the radar, the ENC): one bind group, the shader's
/// `vs_main` and `fs_main`, its output premultiplied-alpha blended over what is drawn already.
pub(crate) fn overlay_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    target_format: wgpu::TextureFormat,
    (label, source): (&str, &str),
    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            buffers,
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

/// Rows of a texture `width` texels wide, `bytes_per_texel` each.
fn write_rows(queue: &wgpu::Queue, texture: &wgpu::Texture, runs: &[RowRun], width: usize, bytes_per_texel: usize) {
    for run in runs {
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x: 0, y: run.first_row, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            &run.data,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some((bytes_per_texel * width) as u32),
                rows_per_image: Some(run.rows),
            },
            wgpu::Extent3d {
                width: width as u32,
                height: run.rows,
                depth_or_array_layers: 1,
            },
        );
    }
}

impl egui_wgpu::CallbackTrait for PpiCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _sd: &egui_wgpu::ScreenDescriptor,
        _enc: &mut wgpu::CommandEncoder,
        res: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(r) = res.get_mut::<PpiResources>() else {
            return Vec::new();
        };
        if (r.spokes, r.cells) != (self.spokes, self.cells) {
            let (echo, age, thresholds) = PpiResources::textures(device, self.spokes, self.cells);
            r.bind_group = PpiResources::bind(device, &r.layout, &r.uniform_buffer, [&echo, &age, &thresholds, &r.trails]);
            (r.echo, r.age, r.thresholds, r.spokes, r.cells) = (echo, age, thresholds, self.spokes, self.cells);
        }
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &r.thresholds,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &self.thresholds,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(self.cells),
                rows_per_image: Some(1),
            },
            wgpu::Extent3d {
                width: self.cells,
                height: 1,
                depth_or_array_layers: 1,
            },
        );
        write_rows(queue, &r.trails, &self.trail_runs, TRAIL_CELLS, 2);
        if let Some(s) = self.trail_serial {
            self.trails_uploaded.store(s, Ordering::Release);
        }
        write_rows(queue, &r.echo, &self.runs, self.cells as usize, 1);
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &r.age,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&self.row_times),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * self.spokes),
                rows_per_image: Some(1),
            },
            wgpu::Extent3d {
                width: self.spokes,
                height: 1,
                depth_or_array_layers: 1,
            },
        );
        queue.write_buffer(&r.uniform_buffer, 0, bytemuck::bytes_of(&self.uniforms));
        self.uploaded.store(self.serial, Ordering::Release);
        Vec::new()
    }

    fn paint(&self, _info: egui::PaintCallbackInfo, pass: &mut wgpu::RenderPass<'static>, res: &egui_wgpu::CallbackResources) {
        let Some(r) = res.get::<PpiResources>() else {
            return;
        };
        pass.set_pipeline(&r.pipeline);
        pass.set_bind_group(0, &r.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::sensors::Spoke;

    fn spoke(k: u16) -> Spoke {
        Spoke {
            time: UtcTime(k as i64),
            spokes_per_rev: 2048,
            angle_rel_bow: k,
            heading_deg: Some(0.0),
            range_m: 1000.0,
            samples: vec![k as u8; 1024],
        }
    }

    /// After an upload reached the GPU, the next frame carries only the rows written since.
    #[test]
    fn only_new_rows_are_uploaded() {
        let mut img = PolarImage::new(2048, 1024, 1000.0);
        let mut up = RadarUploads::default();
        let u: PpiUniforms = bytemuck::Zeroable::zeroed();
        for k in 0..100 {
            img.write_spoke(&spoke(k), None);
        }
        let cb = up.callback(&img, u, UtcTime(0), None, &[]);
        assert_eq!(cb.runs.iter().map(|r| r.rows).sum::<u32>(), 100);
        // prepare() ran: the GPU has everything up to this serial
        cb.uploaded.store(cb.serial, Ordering::Release);
        for k in 100..110 {
            img.write_spoke(&spoke(k), None);
        }
        let cb = up.callback(&img, u, UtcTime(1), None, &[]);
        assert_eq!(cb.runs.len(), 1);
        assert_eq!((cb.runs[0].first_row, cb.runs[0].rows), (100, 10));
        assert_eq!(cb.runs[0].data.len(), 10 * 1024);
        assert_eq!(cb.runs[0].data[0], 100);
        // a frame whose prepare never ran does not lose rows: they come again
        let again = up.callback(&img, u, UtcTime(2), None, &[]);
        assert_eq!(again.runs[0].rows, 10);
    }
}
