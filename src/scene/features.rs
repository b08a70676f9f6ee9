//! What a scene's materials require of the shading code, so pipelines are specialised to it:
//! a scene without transparent materials compiles no refraction path, one without specular
//! materials no reflection chain (and needs no bounces), one without rough specular no GGX lobe,
//! one without point or directional lights no punctual-light loop, and one without a given
//! texture map, alpha cut-out, vertex colours or sky none of their code.

use super::Scene;

/// Shading features a scene uses (each one is a specialisation constant of shade.glsl).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ShadingFeatures {
    /// Some material reflects specularly (reflectance > 0).
    pub reflection: bool,
    /// Some material transmits (transparency > 0): refraction and dielectric Fresnel.
    pub refraction: bool,
    /// Some specular material is rough (roughness > 0): the GGX highlight.
    pub glossy: bool,
    /// Some material emits.
    pub emission: bool,
    /// The scene has point or directional lights (`Scene::punctual_lights`).
    pub punctual: bool,
    /// Some used material has a base-colour texture: the shader samples the texture arrays.
    pub textures: bool,
    /// Some used material has a metallic-roughness, occlusion or emissive texture, or a texture
    /// on TEXCOORD_1 (constant 5).
    pub material_maps: bool,
    /// Some used material has a normal map: tangent frames are read (constant 6).
    pub normal_maps: bool,
    /// Some used material is alpha-masked: both back-ends test alpha on every ray (constant 7).
    pub alpha_mask: bool,
    /// Some placed mesh has vertex colours (constant 8).
    pub vertex_colors: bool,
    /// The scene has a sky: background and dome light (constant 9).
    pub sky: bool,
    /// Texture array images the scene binds (constant 10): lookups compile one case per array.
    pub texture_arrays: u32,
}

impl ShadingFeatures {
    /// Every feature on: the generic pipeline (for measuring what specialisation saves).
    pub const ALL: ShadingFeatures = ShadingFeatures {
        reflection: true,
        refraction: true,
        glossy: true,
        emission: true,
        punctual: true,
        textures: true,
        material_maps: true,
        normal_maps: true,
        alpha_mask: true,
        vertex_colors: true,
        sky: true,
        texture_arrays: super::MAX_TEXTURE_GROUPS as u32,
    };

    pub fn of(scene: &Scene) -> ShadingFeatures {
        // Only materials some mesh uses count.
        let used: std::collections::BTreeSet<u32> = scene.meshes.iter().map(|m| m.material).collect();
        let mats: Vec<_> = used.iter().filter_map(|&i| scene.materials.get(i as usize)).collect();
        let any = |f: &dyn Fn(&super::Material) -> bool| mats.iter().any(|m| f(m));
        ShadingFeatures {
            reflection: any(&|m| m.reflectance > 0.0),
            refraction: any(&|m| m.transparency > 0.0),
            glossy: any(&|m| (m.reflectance > 0.0 || m.transparency > 0.0) && m.roughness > 0.0),
            emission: any(&|m| m.is_emissive()),
            punctual: !scene.punctual_lights.is_empty(),
            textures: any(&|m| m.texture_refs().next().is_some()),
            material_maps: any(&|m| {
                m.metallic_roughness_texture.is_some()
                    || m.occlusion_texture.is_some()
                    || m.emissive_texture.is_some()
                    || m.texture_refs().any(|(_, t, _)| t.tex_coord == 1)
            }),
            normal_maps: any(&|m| m.normal_texture.is_some()),
            alpha_mask: any(&|m| m.is_masked()),
            vertex_colors: scene.meshes.iter().any(|m| !m.colors.is_empty()),
            sky: scene.sky.is_some(),
            texture_arrays: super::plan_textures(scene).map_or(super::MAX_TEXTURE_GROUPS, |p| p.groups.len()) as u32,
        }
    }

    /// Each feature on where either has it.
    pub fn union(&self, o: &ShadingFeatures) -> ShadingFeatures {
        ShadingFeatures {
            reflection: self.reflection || o.reflection,
            refraction: self.refraction || o.refraction,
            glossy: self.glossy || o.glossy,
            emission: self.emission || o.emission,
            punctual: self.punctual || o.punctual,
            textures: self.textures || o.textures,
            material_maps: self.material_maps || o.material_maps,
            normal_maps: self.normal_maps || o.normal_maps,
            alpha_mask: self.alpha_mask || o.alpha_mask,
            vertex_colors: self.vertex_colors || o.vertex_colors,
            sky: self.sky || o.sky,
            texture_arrays: self.texture_arrays.max(o.texture_arrays),
        }
    }

    /// Any path continues past the first hit: bounces matter.
    pub fn needs_bounces(&self) -> bool {
        self.reflection || self.refraction
    }

    /// Names of the features used, for scene-info.
    pub fn names(&self) -> Vec<&'static str> {
        [
            (self.reflection, "reflection"),
            (self.refraction, "refraction"),
            (self.glossy, "glossy"),
            (self.emission, "emission"),
            (self.punctual, "punctual lights"),
            (self.textures, "textures"),
            (self.material_maps, "material maps"),
            (self.normal_maps, "normal maps"),
            (self.alpha_mask, "alpha mask"),
            (self.vertex_colors, "vertex colours"),
            (self.sky, "sky"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect()
    }
}
