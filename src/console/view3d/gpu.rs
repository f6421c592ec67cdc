//! The viewport on the GPU (wgpu through egui_wgpu's paint callback). Owns the pipelines, the
//! offscreen colour and depth targets and the vertex buffers.
//!
//! The scene is drawn in `prepare` into an offscreen target of its own (4x multisampled on a
//! GPU, one sample on a software rasteriser; with a 32-bit depth buffer), then `paint` copies it
//! into egui's frame with one triangle, dimming what the shot's crop leaves out on the way. So
//! the depth test never depends on how the host set up egui's render pass (eframe with or
//! without a depth buffer, or egui_kittest's headless renderer, which has none).

use std::sync::Arc;

use eframe::egui_wgpu::wgpu;
use eframe::egui_wgpu::{self, CallbackResources, CallbackTrait, RenderState, ScreenDescriptor};
use wgpu::util::DeviceExt;

use crate::console::view3d::camera::ClipMatrix;
use crate::console::view3d::scene::{DrawLists, Vertex};

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The offscreen frame: sRGB-encoded values in a plain format, as egui keeps its colours.
const FRAME_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// How the console draws on the adapter it was given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rendering {
    /// The adapter, as wgpu names it.
    pub adapter: String,
    /// A software rasteriser (Mesa's llvmpipe and lavapipe, WARP): the CPU pays for every pixel
    /// and every triangle, so the viewport takes one sample per pixel and egui's shapes are not
    /// feathered (anti-aliased).
    pub software: bool,
    /// Samples per pixel of the viewport's target.
    pub samples: u32,
}

impl Rendering {
    /// The rendering for an adapter of this name and type.
    pub fn new(adapter: &str, device_type: wgpu::DeviceType) -> Rendering {
        let software = device_type == wgpu::DeviceType::Cpu;
        Rendering {
            adapter: adapter.to_string(),
            software,
            samples: if software { 1 } else { 4 },
        }
    }

    /// One line for the operator.
    pub fn describe(&self) -> String {
        if self.software {
            format!(
                "{}: a software rasteriser; {} sample per pixel, shapes not anti-aliased",
                self.adapter, self.samples
            )
        } else {
            format!("{}: {} samples per pixel", self.adapter, self.samples)
        }
    }
}

/// Register the viewport's GPU resources with egui's renderer, drawing as suits its adapter;
/// call once at start-up. Returns how the viewport draws.
pub fn register(render_state: &RenderState) -> Rendering {
    let info = render_state.adapter.get_info();
    let rendering = Rendering::new(&info.name, info.device_type);
    install(render_state, &rendering);
    rendering
}

/// Register the viewport's GPU resources with egui's renderer, drawing as `rendering` says
/// whatever the adapter (the tests draw both sample counts on one software adapter).
pub fn install(render_state: &RenderState, rendering: &Rendering) {
    let renderer = ViewRenderer::new(
        &render_state.device,
        render_state.target_format,
        rendering.samples,
    );
    render_state
        .renderer
        .write()
        .callback_resources
        .insert(renderer);
}

/// One frame of the viewport: what to draw, how, and at what size.
pub struct ViewCallback {
    pub lists: Arc<DrawLists>,
    pub clip_from_world: ClipMatrix,
    pub size_px: [u32; 2],
    /// The background, sRGB.
    pub clear: [f32; 4],
    /// What the copy into egui's frame leaves undimmed (the shot's crop).
    pub keep: Keep,
}

/// What the copy into egui's frame dims: everything outside `rect_uv` (`[left, top, right,
/// bottom]` as fractions of the frame), by `outside_gain` on the sRGB-encoded colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keep {
    pub rect_uv: [f32; 4],
    pub outside_gain: f32,
}

impl Keep {
    /// Nothing dimmed.
    pub const ALL: Keep = Keep {
        rect_uv: [0.0, 0.0, 1.0, 1.0],
        outside_gain: 1.0,
    };

    /// The uniform block of `blit.wgsl`.
    fn uniforms(&self) -> [f32; 8] {
        let [l, t, r, b] = self.rect_uv;
        [l, t, r, b, self.outside_gain, 0.0, 0.0, 0.0]
    }
}

impl ViewCallback {
    /// The egui paint callback for `rect`.
    pub fn into_shape(self, rect: egui::Rect) -> egui::Shape {
        egui::Shape::Callback(egui_wgpu::Callback::new_paint_callback(rect, self))
    }
}

struct Target {
    size_px: [u32; 2],
    /// The multisampled colour target; `None` at one sample, where the scene is drawn into
    /// `resolved` directly.
    multisampled: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
    resolved: wgpu::TextureView,
    blit: wgpu::BindGroup,
}

/// A vertex buffer that grows as needed.
struct Buffer {
    buffer: Option<wgpu::Buffer>,
    vertices: u32,
}

impl Buffer {
    fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, vertices: &[Vertex]) {
        self.vertices = vertices.len() as u32;
        if vertices.is_empty() {
            return;
        }
        let bytes: &[u8] = bytemuck::cast_slice(vertices);
        let fits = self
            .buffer
            .as_ref()
            .is_some_and(|b| b.size() >= bytes.len() as u64);
        if fits {
            queue.write_buffer(self.buffer.as_ref().expect("checked"), 0, bytes);
        } else {
            let size = (bytes.len() as u64).next_power_of_two();
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("view3d vertices"),
                size,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            queue.write_buffer(&buffer, 0, bytes);
            self.buffer = Some(buffer);
        }
    }

    fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        if let (Some(buffer), n) = (&self.buffer, self.vertices)
            && n > 0
        {
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..n, 0..1);
        }
    }
}

struct ViewRenderer {
    samples: u32,
    /// One pipeline per draw list, in [`DrawLists::in_draw_order`]'s order.
    pipelines: [wgpu::RenderPipeline; 4],
    blit: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    uniform_group: wgpu::BindGroup,
    blit_uniforms: wgpu::Buffer,
    blit_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    target: Option<Target>,
    buffers: [Buffer; 4],
}

impl ViewRenderer {
    fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        samples: u32,
    ) -> ViewRenderer {
        let scene_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("view3d scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("scene.wgsl").into()),
        });
        let blit_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("view3d blit"),
            source: wgpu::ShaderSource::Wgsl(include_str!("blit.wgsl").into()),
        });
        let uniform_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view3d uniforms"),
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
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view3d uniforms"),
            contents: bytemuck::cast_slice(&[[0.0_f32; 4]; 4]),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let uniform_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view3d uniforms"),
            layout: &uniform_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            }],
        });
        let scene_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("view3d scene"),
            bind_group_layouts: &[Some(&uniform_layout)],
            immediate_size: 0,
        });
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4],
        };
        let scene_pipeline = |topology, depth_write: bool, blend, cull_mode| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("view3d scene"),
                layout: Some(&scene_layout),
                vertex: wgpu::VertexState {
                    module: &scene_shader,
                    entry_point: Some("vs_scene"),
                    compilation_options: Default::default(),
                    buffers: &[Some(vertex_layout.clone())],
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    cull_mode,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &scene_shader,
                    entry_point: Some("fs_scene"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: FRAME_FORMAT,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let solids = scene_pipeline(
            wgpu::PrimitiveTopology::TriangleList,
            true,
            Some(wgpu::BlendState::REPLACE),
            None,
        );
        let lines = scene_pipeline(
            wgpu::PrimitiveTopology::LineList,
            true,
            Some(wgpu::BlendState::ALPHA_BLENDING),
            None,
        );
        let translucent = scene_pipeline(
            wgpu::PrimitiveTopology::TriangleList,
            false,
            Some(wgpu::BlendState::ALPHA_BLENDING),
            Some(wgpu::Face::Back),
        );
        let enclosing = scene_pipeline(
            wgpu::PrimitiveTopology::TriangleList,
            false,
            Some(wgpu::BlendState::ALPHA_BLENDING),
            Some(wgpu::Face::Front),
        );
        let blit_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view3d blit"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let blit_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("view3d blit"),
            bind_group_layouts: &[Some(&blit_layout)],
            immediate_size: 0,
        });
        let blit = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("view3d blit"),
            layout: Some(&blit_pipeline_layout),
            vertex: wgpu::VertexState {
                module: &blit_shader,
                entry_point: Some("vs_blit"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &blit_shader,
                entry_point: Some(if target_format.is_srgb() {
                    "fs_blit_srgb"
                } else {
                    "fs_blit"
                }),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target_format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("view3d blit"),
            ..Default::default()
        });
        let blit_uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view3d blit"),
            contents: bytemuck::cast_slice(&Keep::ALL.uniforms()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        ViewRenderer {
            samples,
            pipelines: [solids, lines, translucent, enclosing],
            blit,
            uniforms,
            uniform_group,
            blit_uniforms,
            blit_layout,
            sampler,
            target: None,
            buffers: std::array::from_fn(|_| Buffer {
                buffer: None,
                vertices: 0,
            }),
        }
    }

    fn target(&mut self, device: &wgpu::Device, size_px: [u32; 2]) -> &Target {
        if self.target.as_ref().is_none_or(|t| t.size_px != size_px) {
            let texture = |label, format, samples, usage| {
                device
                    .create_texture(&wgpu::TextureDescriptor {
                        label: Some(label),
                        size: wgpu::Extent3d {
                            width: size_px[0],
                            height: size_px[1],
                            depth_or_array_layers: 1,
                        },
                        mip_level_count: 1,
                        sample_count: samples,
                        dimension: wgpu::TextureDimension::D2,
                        format,
                        usage,
                        view_formats: &[],
                    })
                    .create_view(&wgpu::TextureViewDescriptor::default())
            };
            let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
            let resolved = texture(
                "view3d frame",
                FRAME_FORMAT,
                1,
                attachment | wgpu::TextureUsages::TEXTURE_BINDING,
            );
            let blit = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("view3d blit"),
                layout: &self.blit_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&resolved),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: self.blit_uniforms.as_entire_binding(),
                    },
                ],
            });
            self.target = Some(Target {
                size_px,
                multisampled: (self.samples > 1)
                    .then(|| texture("view3d msaa", FRAME_FORMAT, self.samples, attachment)),
                depth: texture("view3d depth", DEPTH_FORMAT, self.samples, attachment),
                resolved,
                blit,
            });
        }
        self.target.as_ref().expect("just made")
    }
}

impl CallbackTrait for ViewCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(renderer) = resources.get_mut::<ViewRenderer>() else {
            return Vec::new();
        };
        if self.size_px[0] == 0 || self.size_px[1] == 0 {
            return Vec::new();
        }
        queue.write_buffer(
            &renderer.uniforms,
            0,
            bytemuck::cast_slice(&self.clip_from_world),
        );
        queue.write_buffer(
            &renderer.blit_uniforms,
            0,
            bytemuck::cast_slice(&self.keep.uniforms()),
        );
        let lists = self.lists.in_draw_order();
        for (buffer, vertices) in renderer.buffers.iter_mut().zip(lists) {
            buffer.upload(device, queue, vertices);
        }
        renderer.target(device, self.size_px);
        let renderer = &*renderer;
        let target = renderer.target.as_ref().expect("made above");
        let [r, g, b, a] = self.clear.map(f64::from);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("view3d scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target.multisampled.as_ref().unwrap_or(&target.resolved),
                resolve_target: target.multisampled.as_ref().map(|_| &target.resolved),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                    store: if target.multisampled.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
                depth_slice: None,
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &renderer.uniform_group, &[]);
        for (pipeline, buffer) in renderer.pipelines.iter().zip(&renderer.buffers) {
            pass.set_pipeline(pipeline);
            buffer.draw(&mut pass);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        let Some(renderer) = resources.get::<ViewRenderer>() else {
            return;
        };
        let Some(target) = renderer
            .target
            .as_ref()
            .filter(|t| t.size_px == self.size_px)
        else {
            return;
        };
        pass.set_pipeline(&renderer.blit);
        pass.set_bind_group(0, &target.blit, &[]);
        pass.draw(0..3, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_software_rasteriser_draws_one_sample_per_pixel() {
        let cpu = Rendering::new("llvmpipe (LLVM 15.0.6, 256 bits)", wgpu::DeviceType::Cpu);
        assert!(cpu.software);
        assert_eq!(cpu.samples, 1);
        assert!(cpu.describe().contains("software rasteriser"));
        let gpu = Rendering::new("NVIDIA H100", wgpu::DeviceType::DiscreteGpu);
        assert!(!gpu.software);
        assert_eq!(gpu.samples, 4);
        assert!(!gpu.describe().contains("software"));
    }

    #[test]
    fn the_blit_uniforms_carry_the_kept_rectangle_and_the_gain() {
        let keep = Keep {
            rect_uv: [0.1, 0.2, 0.9, 0.8],
            outside_gain: 0.5,
        };
        assert_eq!(keep.uniforms(), [0.1, 0.2, 0.9, 0.8, 0.5, 0.0, 0.0, 0.0]);
        assert_eq!(Keep::ALL.uniforms()[4], 1.0);
    }
}
