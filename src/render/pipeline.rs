//! The particle pipeline: instanced quads, a view uniform and the mask array.

use bevy::core_pipeline::core_2d::CORE_2D_DEPTH_FORMAT;
use bevy::mesh::VertexBufferLayout;
use bevy::prelude::*;
use bevy::render::render_resource::binding_types::{sampler, texture_2d_array, uniform_buffer};
use bevy::render::render_resource::{
    BindGroupLayoutDescriptor, BindGroupLayoutEntries, BlendComponent, BlendFactor, BlendOperation,
    BlendState, ColorTargetState, ColorWrites, CompareFunction, DepthBiasState, DepthStencilState,
    FragmentState, MultisampleState, PrimitiveState, RenderPipelineDescriptor, SamplerBindingType,
    ShaderStages, SpecializedRenderPipeline, StencilFaceState, StencilState, TextureFormat,
    TextureSampleType, VertexAttribute, VertexFormat, VertexState, VertexStepMode,
};
use bevy::render::view::ViewUniform;

use super::extract::ParticleInstance;

/// The particle shader's handle.
#[derive(Resource, Clone)]
pub struct ParticleShader(pub Handle<Shader>);

/// The layouts and shader of the particle pipeline.
#[derive(Resource, Clone)]
pub struct ParticlePipeline {
    /// Group 0: the view uniform (dynamic offset).
    pub view_layout: BindGroupLayoutDescriptor,
    /// Group 1: the mask array and its sampler.
    pub masks_layout: BindGroupLayoutDescriptor,
    shader: Handle<Shader>,
}

/// What the pipeline is specialised on: the view's colour format and sample count, and the
/// blend state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ParticlePipelineKey {
    /// The view target's format.
    pub format: TextureFormat,
    /// MSAA samples.
    pub samples: u32,
    /// Multiply blending (else premultiplied alpha, which also draws additive systems).
    pub multiply: bool,
}

/// Premultiplied alpha (`src + dst · (1 − src.a)`: alpha and additive systems), or multiply
/// (`dst · src + dst · (1 − src.a)` with a premultiplied `src`, so `dst · (1 − a + colour · a)`;
/// the target's alpha kept).
fn blend_state(multiply: bool) -> BlendState {
    if !multiply {
        return BlendState::PREMULTIPLIED_ALPHA_BLENDING;
    }
    BlendState {
        color: BlendComponent {
            src_factor: BlendFactor::Dst,
            dst_factor: BlendFactor::OneMinusSrcAlpha,
            operation: BlendOperation::Add,
        },
        alpha: BlendComponent {
            src_factor: BlendFactor::Zero,
            dst_factor: BlendFactor::One,
            operation: BlendOperation::Add,
        },
    }
}

/// Group 0 of the particle and overlay pipelines: the view uniform (one descriptor, so the
/// pipeline cache gives both the same layout and one view bind group serves both).
pub(super) fn view_layout() -> BindGroupLayoutDescriptor {
    BindGroupLayoutDescriptor::new(
        "ips_particle_view_layout",
        &BindGroupLayoutEntries::single(ShaderStages::VERTEX, uniform_buffer::<ViewUniform>(true)),
    )
}

/// `RenderStartup`: makes the layouts.
pub fn init_particle_pipeline(mut commands: Commands, shader: Res<ParticleShader>) {
    let view_layout = view_layout();
    let masks_layout = BindGroupLayoutDescriptor::new(
        "ips_particle_masks_layout",
        &BindGroupLayoutEntries::sequential(
            ShaderStages::FRAGMENT,
            (
                texture_2d_array(TextureSampleType::Float { filterable: true }),
                sampler(SamplerBindingType::Filtering),
            ),
        ),
    );
    commands.insert_resource(ParticlePipeline {
        view_layout,
        masks_layout,
        shader: shader.0.clone(),
    });
}

impl SpecializedRenderPipeline for ParticlePipeline {
    type Key = ParticlePipelineKey;

    fn specialize(&self, key: Self::Key) -> RenderPipelineDescriptor {
        let instances = VertexBufferLayout {
            array_stride: size_of::<ParticleInstance>() as u64,
            step_mode: VertexStepMode::Instance,
            attributes: vec![
                VertexAttribute {
                    format: VertexFormat::Float32x2,
                    offset: 0,
                    shader_location: 0,
                },
                VertexAttribute {
                    format: VertexFormat::Uint32,
                    offset: 8,
                    shader_location: 1,
                },
                VertexAttribute {
                    format: VertexFormat::Uint32,
                    offset: 12,
                    shader_location: 2,
                },
                VertexAttribute {
                    format: VertexFormat::Unorm8x4,
                    offset: 16,
                    shader_location: 3,
                },
            ],
        };
        RenderPipelineDescriptor {
            label: Some("ips_particle_pipeline".into()),
            layout: vec![self.view_layout.clone(), self.masks_layout.clone()],
            vertex: VertexState {
                shader: self.shader.clone(),
                buffers: vec![instances],
                ..default()
            },
            fragment: Some(FragmentState {
                shader: self.shader.clone(),
                targets: vec![Some(ColorTargetState {
                    format: key.format,
                    blend: Some(blend_state(key.multiply)),
                    write_mask: ColorWrites::ALL,
                })],
                ..default()
            }),
            primitive: PrimitiveState::default(),
            // Blended particles read depth (to sit behind opaque 2D meshes) but never write it.
            depth_stencil: Some(DepthStencilState {
                format: CORE_2D_DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(CompareFunction::GreaterEqual),
                stencil: StencilState {
                    front: StencilFaceState::IGNORE,
                    back: StencilFaceState::IGNORE,
                    read_mask: 0,
                    write_mask: 0,
                },
                bias: DepthBiasState::default(),
            }),
            multisample: MultisampleState {
                count: key.samples,
                mask: !0,
                alpha_to_coverage_enabled: false,
            },
            ..default()
        }
    }
}
