//! The particle shader's eases, read back from the GPU: a compute shader that imports the
//! crate's shader library `bevy_ips::ease` (the one the particle shader draws curves with)
//! evaluates every `EaseFunction` of bevy_math 0.19 at 1,000 points, and each value is within
//! 1e-3 of `EaseFunction::sample`.

use std::sync::{Arc, Mutex};

use bevy::math::curve::Curve;
use bevy::prelude::*;
use bevy::render::extract_resource::{ExtractResource, ExtractResourcePlugin};
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::binding_types::{storage_buffer, storage_buffer_read_only};
use bevy::render::render_resource::*;
use bevy::render::renderer::{RenderContext, RenderDevice, RenderGraph};
use bevy::render::storage::{GpuShaderBuffer, ShaderBuffer};
use bevy::render::{Render, RenderApp, RenderSystems};
use bevy::window::ExitCondition;
use bevy_ips::prelude::*;
use bevy_ips::sim::{ease_words, every_ease};

/// Points per ease, over 0..=1.
const POINTS: usize = 1000;

const SHADER: &str = "
#import bevy_ips::ease::ease
@group(0) @binding(0) var<storage, read> eases: array<u32>;
@group(0) @binding(1) var<storage, read_write> out: array<f32>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&out)) {
        return;
    }
    let e = i / 1000u;
    let t = f32(i % 1000u) / 999.0;
    out[i] = ease(eases[2u * e], bitcast<f32>(eases[2u * e + 1u]), t);
}
";

#[derive(Resource, ExtractResource, Clone)]
struct Buffers {
    eases: Handle<ShaderBuffer>,
    out: Handle<ShaderBuffer>,
    shader: Handle<Shader>,
    len: u32,
}

#[derive(Resource)]
struct EasePipeline {
    layout: BindGroupLayoutDescriptor,
    id: CachedComputePipelineId,
}

#[derive(Resource)]
struct EaseBindGroup(BindGroup);

pub fn the_shaders_eases_are_bevy_maths_read_back_from_the_gpu() -> Result<(), String> {
    let eases = every_ease();
    let words: Vec<u32> = eases.iter().flat_map(|e| ease_words(e).unwrap()).collect();
    let len = eases.len() * POINTS;
    let got: Arc<Mutex<Option<Vec<f32>>>> = Arc::default();
    let mut app = App::new();
    let window = WindowPlugin {
        primary_window: None,
        exit_condition: ExitCondition::DontExit,
        ..default()
    };
    app.add_plugins((
        DefaultPlugins
            .build()
            .disable::<bevy::winit::WinitPlugin>()
            .set(window),
        IpsPlugin::default(),
        ExtractResourcePlugin::<Buffers>::default(),
    ));
    if let Some(render) = app.get_sub_app_mut(RenderApp) {
        render
            .add_systems(
                Render,
                (
                    queue_pipeline
                        .in_set(RenderSystems::PrepareResources)
                        .run_if(not(resource_exists::<EasePipeline>)),
                    bind.in_set(RenderSystems::PrepareBindGroups)
                        .run_if(not(resource_exists::<EaseBindGroup>)),
                ),
            )
            .add_systems(RenderGraph, dispatch);
    } else {
        return Err("no render app".into());
    }
    let world = app.world_mut();
    let shader = world
        .resource_mut::<Assets<Shader>>()
        .add(Shader::from_wgsl(SHADER, "ease_readback.wgsl"));
    let mut input = ShaderBuffer::from(words);
    input.buffer_description.usage |= BufferUsages::STORAGE;
    // NaN until the shader has written: a frame read before it ran is told apart.
    let mut output = ShaderBuffer::from(vec![f32::NAN; len]);
    output.buffer_description.usage |= BufferUsages::COPY_SRC;
    let mut buffers = world.resource_mut::<Assets<ShaderBuffer>>();
    let (eases_buffer, out) = (buffers.add(input), buffers.add(output));
    world.insert_resource(Buffers {
        eases: eases_buffer,
        out: out.clone(),
        shader,
        len: len as u32,
    });
    let sink = got.clone();
    world
        .spawn(Readback::buffer(out))
        .observe(move |event: On<ReadbackComplete>| {
            let data: Vec<f32> = event.to_shader_type();
            if data.iter().all(|v| !v.is_nan()) {
                *sink.lock().unwrap() = Some(data);
            }
        });
    app.finish();
    app.cleanup();
    for _ in 0..600 {
        app.update();
        if got.lock().unwrap().is_some() {
            break;
        }
    }
    let data = got
        .lock()
        .unwrap()
        .take()
        .ok_or("the compute shader's values never came back")?;
    let mut worst = (0.0f32, String::new());
    for (k, ease) in eases.iter().enumerate() {
        for i in 0..POINTS {
            let t = i as f32 / (POINTS - 1) as f32;
            let want = ease.sample_clamped(t);
            let d = (data[k * POINTS + i] - want).abs();
            if d > worst.0 {
                worst = (
                    d,
                    format!("{ease:?} at {t}: {} (want {want})", data[k * POINTS + i]),
                );
            }
        }
    }
    println!("    worst difference {:e}: {}", worst.0, worst.1);
    if worst.0 > 1e-3 {
        return Err(format!("an ease is off by {:e}: {}", worst.0, worst.1));
    }
    Ok(())
}

fn queue_pipeline(mut commands: Commands, cache: Res<PipelineCache>, buffers: Res<Buffers>) {
    let layout = BindGroupLayoutDescriptor::new(
        "ease readback",
        &BindGroupLayoutEntries::sequential(
            ShaderStages::COMPUTE,
            (
                storage_buffer_read_only::<Vec<u32>>(false),
                storage_buffer::<Vec<f32>>(false),
            ),
        ),
    );
    let id = cache.queue_compute_pipeline(ComputePipelineDescriptor {
        label: Some("ease readback".into()),
        layout: vec![layout.clone()],
        shader: buffers.shader.clone(),
        ..default()
    });
    commands.insert_resource(EasePipeline { layout, id });
}

fn bind(
    mut commands: Commands,
    pipeline: Option<Res<EasePipeline>>,
    device: Res<RenderDevice>,
    cache: Res<PipelineCache>,
    buffers: Res<Buffers>,
    gpu: Res<RenderAssets<GpuShaderBuffer>>,
) {
    let (Some(pipeline), Some(eases), Some(out)) =
        (pipeline, gpu.get(&buffers.eases), gpu.get(&buffers.out))
    else {
        return;
    };
    let group = device.create_bind_group(
        None,
        &cache.get_bind_group_layout(&pipeline.layout),
        &BindGroupEntries::sequential((
            eases.buffer.as_entire_buffer_binding(),
            out.buffer.as_entire_buffer_binding(),
        )),
    );
    commands.insert_resource(EaseBindGroup(group));
}

fn dispatch(
    mut context: RenderContext,
    cache: Res<PipelineCache>,
    pipeline: Option<Res<EasePipeline>>,
    group: Option<Res<EaseBindGroup>>,
    buffers: Res<Buffers>,
) {
    let (Some(pipeline), Some(group)) = (pipeline, group) else {
        return;
    };
    let Some(compute) = cache.get_compute_pipeline(pipeline.id) else {
        return;
    };
    let mut pass = context
        .command_encoder()
        .begin_compute_pass(&ComputePassDescriptor {
            label: Some("ease readback"),
            ..default()
        });
    pass.set_bind_group(0, &group.0, &[]);
    pass.set_pipeline(compute);
    pass.dispatch_workgroups(buffers.len.div_ceil(64), 1, 1);
}
