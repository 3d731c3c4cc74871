//! The caller's output textures: their formats, the checks [`Targets::validate`] makes, and
//! [`create_targets`] for callers that want three that pass them; the same for many views at
//! once in texture layers ([`Targets::validate_layers`], [`create_layered_targets`]).

use super::pipelines::TargetViews;
use crate::error::{Error, Result};

/// Format of the depth target: `r32float`.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// Format of the barycentric target: `rg32float` (u, v).
pub const BARY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Float;
/// Format of the triangle-id target: `r32uint`.
pub const IDS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// Format of the optional instance-id target: `r32uint`.
pub const INSTANCE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The three formats in target order (depth, bary, ids), as the resolve pass binds them.
pub const FORMATS: [wgpu::TextureFormat; 3] = [DEPTH_FORMAT, BARY_FORMAT, IDS_FORMAT];

/// The caller's output textures. All three must have the same size (any size up to the
/// device's `max_texture_dimension_2d`), be 2-D with one mip level and one sample, include
/// `TextureUsages::STORAGE_BINDING`, and have the formats [`DEPTH_FORMAT`] (`r32float`),
/// [`BARY_FORMAT`] (`rg32float`) and [`IDS_FORMAT`] (`r32uint`). Add `TEXTURE_BINDING` to
/// sample them in your own passes and `COPY_SRC` to read them back. The optional `instance`
/// target ([`INSTANCE_FORMAT`], `r32uint`, the same rules) gets each pixel's instance id
/// (`Instance::id`; `u32::MAX` on a miss; 0 for a scene uploaded from a bare `Geometry`).
pub struct Targets<'a> {
    pub depth: &'a wgpu::Texture,
    pub bary: &'a wgpu::Texture,
    pub ids: &'a wgpu::Texture,
    pub instance: Option<&'a wgpu::Texture>,
}

impl<'a> Targets<'a> {
    /// The three required targets, no instance target.
    pub fn new(
        depth: &'a wgpu::Texture,
        bary: &'a wgpu::Texture,
        ids: &'a wgpu::Texture,
    ) -> Targets<'a> {
        Targets {
            depth,
            bary,
            ids,
            instance: None,
        }
    }

    /// These targets with an instance-id target.
    pub fn with_instance(mut self, instance: &'a wgpu::Texture) -> Targets<'a> {
        self.instance = Some(instance);
        self
    }

    /// Checks formats, usages and sizes; returns (width, height).
    pub fn validate(&self) -> Result<(u32, u32)> {
        check(self.named(), Layers::One)
    }

    fn named(&self) -> Named<'a> {
        let optional = self.instance.map(|t| ("instance", t, INSTANCE_FORMAT));
        [
            ("depth", self.depth, DEPTH_FORMAT),
            ("bary", self.bary, BARY_FORMAT),
            ("ids", self.ids, IDS_FORMAT),
        ]
        .into_iter()
        .chain(optional)
        .collect()
    }

    /// [`Targets::validate`] for many views at once
    /// ([`RayCaster::prepare_views`](super::RayCaster::prepare_views)): each texture a 2-D
    /// array of at least `views` layers, view `k` writing layer `k`
    /// ([`create_layered_targets`] makes three that pass); returns the size of one layer.
    pub fn validate_layers(&self, views: u32) -> Result<(u32, u32)> {
        check(self.named(), Layers::AtLeast(views))
    }

    /// Single-layer 2-D views of layer `k`, for the resolve of view `k`.
    pub(crate) fn layer_views(&self, k: u32) -> TargetViews {
        let v = |t: &wgpu::Texture| {
            t.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: k,
                array_layer_count: Some(1),
                ..Default::default()
            })
        };
        TargetViews {
            views: [self.depth, self.bary, self.ids].map(v),
            instance: self.instance.map(v),
        }
    }

    /// Default views of the textures, for the resolve.
    pub(crate) fn views(&self) -> TargetViews {
        let v = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        TargetViews {
            views: [self.depth, self.bary, self.ids].map(v),
            instance: self.instance.map(v),
        }
    }
}

/// How many layers [`check`] asks each target for.
#[derive(Clone, Copy)]
enum Layers {
    One,
    AtLeast(u32),
}

type Named<'a> = Vec<(&'static str, &'a wgpu::Texture, wgpu::TextureFormat)>;

/// The checks of [`Targets::validate`] and [`Targets::validate_layers`]; returns the size.
fn check(named: Named<'_>, layers: Layers) -> Result<(u32, u32)> {
    let mut size = None;
    for (name, tex, fmt) in named {
        if tex.format() != fmt {
            return Err(Error::InvalidArgument(format!(
                "{name} target has format {:?}; it must be {fmt:?}",
                tex.format()
            )));
        }
        if !tex.usage().contains(wgpu::TextureUsages::STORAGE_BINDING) {
            return Err(Error::InvalidArgument(format!(
                "{name} target lacks TextureUsages::STORAGE_BINDING (has {:?})",
                tex.usage()
            )));
        }
        // The resolve binds a default view (one layer's view for layered targets): with more
        // than one mip level or layer that view is not the single storage view its layout
        // takes, and wgpu would raise a validation error (or panic without an error scope)
        // instead of an `Error`.
        let (layers_ok, want) = match layers {
            Layers::One => (tex.depth_or_array_layers() == 1, "one layer".to_string()),
            Layers::AtLeast(n) => (
                tex.depth_or_array_layers() >= n,
                format!("at least {n} layers (one per view)"),
            ),
        };
        if tex.dimension() != wgpu::TextureDimension::D2
            || !layers_ok
            || tex.sample_count() != 1
            || tex.mip_level_count() != 1
        {
            return Err(Error::InvalidArgument(format!(
                "{name} target must be a single-sampled 2-D texture with {want} and one \
                 mip level (has {:?}, {} layers, {} samples, {} mip levels)",
                tex.dimension(),
                tex.depth_or_array_layers(),
                tex.sample_count(),
                tex.mip_level_count()
            )));
        }
        let s = (tex.width(), tex.height());
        match size {
            None => size = Some(s),
            Some(o) if o != s => {
                return Err(Error::InvalidArgument(format!(
                    "target sizes differ: {}x{} and {}x{}",
                    o.0, o.1, s.0, s.1
                )))
            }
            _ => {}
        }
    }
    Ok(size.unwrap())
}

/// Creates three textures that satisfy [`Targets`], with `extra` usages added.
pub fn create_targets(
    device: &wgpu::Device,
    width: u32,
    height: u32,
    extra: wgpu::TextureUsages,
) -> [wgpu::Texture; 3] {
    [
        ("tuvcast depth", DEPTH_FORMAT),
        ("tuvcast bary", BARY_FORMAT),
        ("tuvcast ids", IDS_FORMAT),
    ]
    .map(|(label, format)| target(device, label, format, [width, height, 1], extra))
}

/// Creates three textures that satisfy [`Targets::validate_layers`] for `layers` views, with
/// `extra` usages added (an instance target of as many layers: the third of another call).
pub fn create_layered_targets(
    device: &wgpu::Device,
    width: u32,
    height: u32,
    layers: u32,
    extra: wgpu::TextureUsages,
) -> [wgpu::Texture; 3] {
    [
        ("tuvcast depth layers", DEPTH_FORMAT),
        ("tuvcast bary layers", BARY_FORMAT),
        ("tuvcast ids layers", IDS_FORMAT),
    ]
    .map(|(label, format)| target(device, label, format, [width, height, layers], extra))
}

/// Creates an instance-id target ([`Targets::instance`]), with `extra` usages added.
pub fn create_instance_target(
    device: &wgpu::Device,
    width: u32,
    height: u32,
    extra: wgpu::TextureUsages,
) -> wgpu::Texture {
    let label = "tuvcast instance";
    target(device, label, INSTANCE_FORMAT, [width, height, 1], extra)
}

fn target(
    device: &wgpu::Device,
    label: &str,
    format: wgpu::TextureFormat,
    [width, height, layers]: [u32; 3],
    extra: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: layers,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::STORAGE_BINDING | extra,
        view_formats: &[],
    })
}
