//! What an adapter needs to draw GPU fields, and why one cannot.

use bevy::render::render_resource::{DownlevelFlags, WgpuFeatures};
use bevy::render::renderer::{RenderAdapter, RenderDevice};

/// The storage buffers the field's passes bind in one stage, at most: the field pass and
/// the cull bind 8 each (the winds' count is a uniform), the readback 7, a draw 5 in its
/// vertex stage and 1 in its fragment stage. WebGPU's default limit is 8.
const PASS_STORAGE_BUFFERS: u32 = 8;

/// The largest storage binding a device without one in hand is taken to allow: WebGPU's
/// default `max_storage_buffer_binding_size`, 128 MiB.
pub const DEFAULT_BINDING_BYTES: u64 = 128 << 20;

/// The most bytes one storage binding of `device` may hold (the least of its storage
/// binding and buffer limits); [`DEFAULT_BINDING_BYTES`] without a device. Every field
/// buffer whose size comes from input is held against it before it is made.
pub(crate) fn binding_limit(device: Option<&RenderDevice>) -> u64 {
    device.map_or(DEFAULT_BINDING_BYTES, |d| {
        let limits = d.limits();
        limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size)
    })
}

/// Why `adapter` cannot run the field pass, if it cannot.
pub(crate) fn unsupported(adapter: &RenderAdapter, device: &RenderDevice) -> Option<String> {
    let compute = adapter
        .get_downlevel_capabilities()
        .flags
        .contains(DownlevelFlags::COMPUTE_SHADERS);
    refusal(
        compute,
        device
            .features()
            .contains(WgpuFeatures::INDIRECT_FIRST_INSTANCE),
        device.limits().max_storage_buffers_per_shader_stage,
    )
}

/// Why an adapter cannot run the field pass, if it cannot: no compute shaders (WebGL2),
/// no indirect draws from a first instance (each chunk's draw starts at its blades in
/// the view's share of the kept blades), or too few storage buffers a stage.
fn refusal(compute: bool, first_instance: bool, storage_buffers: u32) -> Option<String> {
    if !compute {
        return Some("it has no compute shaders (WebGL2, say)".into());
    }
    if !first_instance {
        return Some("it cannot start an indirect draw at a first instance".into());
    }
    (storage_buffers < PASS_STORAGE_BUFFERS).then(|| {
        format!(
            "it binds {storage_buffers} storage buffers a shader stage, and the field pass \
             needs {PASS_STORAGE_BUFFERS}"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::refusal;

    #[test]
    fn an_adapter_without_compute_or_storage_buffers_is_named_with_the_limit() {
        assert!(
            refusal(false, true, 8)
                .expect("refused")
                .contains("compute")
        );
        assert!(
            refusal(true, false, 8)
                .expect("refused")
                .contains("first instance")
        );
        let why = refusal(true, true, 4).expect("refused");
        assert!(why.contains('4') && why.contains('8'), "{why}");
        assert_eq!(refusal(true, true, 8), None);
        assert_eq!(refusal(true, true, 16), None);
    }
}
