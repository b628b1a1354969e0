//! The particle pipeline: one triangle per particle read from storage buffers, a view uniform
//! and the mask array.

use bevy::core_pipeline::core_2d::CORE_2D_DEPTH_FORMAT;
use bevy::prelude::*;
use bevy::render::render_resource::binding_types::{
    sampler, storage_buffer_read_only, texture_2d_array, uniform_buffer,
};
use bevy::render::render_resource::{
    BindGroupLayoutDescriptor, BindGroupLayoutEntries, BlendComponent, BlendFactor, BlendOperation,
    BlendState, ColorTargetState, ColorWrites, CompareFunction, DepthBiasState, DepthStencilState,
    FragmentState, MultisampleState, PrimitiveState, RenderPipelineDescriptor, SamplerBindingType,
    ShaderStages, SpecializedRenderPipeline, StencilFaceState, StencilState, TextureFormat,
    TextureSampleType, VertexState,
};
use bevy::render::view::ViewUniform;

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
    /// Group 2: the particles (in pool order), the drawing order, the frame uniform (the lag
    /// and the number of systems), the per-system table and the particles' life words, read in the
    /// vertex stage.
    pub data_layout: BindGroupLayoutDescriptor,
    shader: Handle<Shader>,
}

/// What the pipeline is specialised on: the view's colour format and sample count, the blend
/// state, and whether the vertex shader has the code for life words.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ParticlePipelineKey {
    /// The view target's format.
    pub format: TextureFormat,
    /// MSAA samples.
    pub samples: u32,
    /// Multiply blending (else premultiplied alpha, which also draws additive systems).
    pub multiply: bool,
    /// The vertex shader draws curves, flipbooks and rotation from life words (the
    /// `ANY_LIFE_WORDS` shader def). Without it the shader is the plain one: a software
    /// rasteriser runs a branch's code even when no vertex takes it, and this code doubles its
    /// vertex cost.
    pub life_words: bool,
    /// The liquid look's offscreen pass (the `LIQUID` shader def): each particle a soft disk
    /// `spread` times its size across, its colour times its weight and the weight in alpha,
    /// added (never blended) into a half-float target.
    pub liquid: bool,
    /// Ribbons (the `RIBBON` shader def): six vertices a drawn slot, the segment from its
    /// particle to the next of its strand.
    pub ribbon: bool,
}

/// Premultiplied alpha (`src + dst · (1 − src.a)`: alpha and additive systems), or multiply
/// (`dst · src + dst · (1 − src.a)` with a premultiplied `src`, so `dst · (1 − a + colour · a)`;
/// the target's alpha kept).
fn blend_state(multiply: bool, liquid: bool) -> BlendState {
    if liquid {
        let add = BlendComponent {
            src_factor: BlendFactor::One,
            dst_factor: BlendFactor::One,
            operation: BlendOperation::Add,
        };
        return BlendState {
            color: add,
            alpha: add,
        };
    }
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

/// A pass drawn over the view among the 2D items (the field overlay, a liquid's surface):
/// `shader`'s vertex and fragment with `layout`, premultiplied alpha into the view's `format`
/// at its `samples`, reading the 2D depth (behind opaque items) and never writing it.
pub(super) fn over_view_pipeline(
    label: &'static str,
    layout: Vec<BindGroupLayoutDescriptor>,
    shader: &Handle<Shader>,
    (format, samples): (TextureFormat, u32),
) -> RenderPipelineDescriptor {
    RenderPipelineDescriptor {
        label: Some(label.into()),
        layout,
        vertex: VertexState {
            shader: shader.clone(),
            ..default()
        },
        fragment: Some(FragmentState {
            shader: shader.clone(),
            targets: vec![Some(ColorTargetState {
                format,
                blend: Some(BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                write_mask: ColorWrites::ALL,
            })],
            ..default()
        }),
        depth_stencil: Some(DepthStencilState {
            format: CORE_2D_DEPTH_FORMAT,
            depth_write_enabled: Some(false),
            depth_compare: Some(CompareFunction::GreaterEqual),
            stencil: default(),
            bias: default(),
        }),
        multisample: MultisampleState {
            count: samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        },
        ..default()
    }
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
    let data_layout = BindGroupLayoutDescriptor::new(
        "ips_particle_data_layout",
        &BindGroupLayoutEntries::sequential(
            ShaderStages::VERTEX,
            (
                storage_buffer_read_only::<u32>(false),
                storage_buffer_read_only::<u32>(false),
                uniform_buffer::<UVec4>(false),
                storage_buffer_read_only::<u32>(false),
                storage_buffer_read_only::<u32>(false),
            ),
        ),
    );
    commands.insert_resource(ParticlePipeline {
        view_layout,
        masks_layout,
        data_layout,
        shader: shader.0.clone(),
    });
}

/// The shader defs of `key`: `ANY_LIFE_WORDS`, `LIQUID`, `RIBBON`.
fn shader_defs(key: ParticlePipelineKey) -> Vec<bevy::shader::ShaderDefVal> {
    let mut defs = Vec::new();
    if key.life_words {
        defs.push("ANY_LIFE_WORDS".into());
    }
    if key.liquid {
        defs.push("LIQUID".into());
    }
    if key.ribbon {
        defs.push("RIBBON".into());
    }
    defs
}

impl SpecializedRenderPipeline for ParticlePipeline {
    type Key = ParticlePipelineKey;

    fn specialize(&self, key: Self::Key) -> RenderPipelineDescriptor {
        RenderPipelineDescriptor {
            label: Some("ips_particle_pipeline".into()),
            layout: vec![
                self.view_layout.clone(),
                self.masks_layout.clone(),
                self.data_layout.clone(),
            ],
            // No vertex buffers: the vertex shader reads the particle from group 2.
            vertex: VertexState {
                shader: self.shader.clone(),
                shader_defs: shader_defs(key),
                ..default()
            },
            fragment: Some(FragmentState {
                shader: self.shader.clone(),
                shader_defs: shader_defs(key),
                targets: vec![Some(ColorTargetState {
                    format: key.format,
                    blend: Some(blend_state(key.multiply, key.liquid)),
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
