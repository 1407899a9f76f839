// Materials: a Lambertian workpiece. POV-Ray's diffuse term is albedo * (N.L) with brilliance 1.
#macro Povscan_Lambert_Finish(Albedo)
finish { ambient 0 emission 0 diffuse Albedo brilliance 1 specular 0 phong 0 reflection 0 }
#end

// Povscan_Sheet_Texture: a part's material under the laser sheet (docs/materials.md). The texture
// map's pattern is the sheet's irradiance S (Povscan_Sheet, declared by the frame: the probe
// frame's Povscan_Laser_Sheet, placed by Povscan_ProbeToPov). POV-Ray shades both entries in full
// and mixes the two colours as (1 - S) unlit + S lit, so every term of the laser's direct light
// (diffuse, highlight) is S times its value under the point light at O, and the mirror term,
// in both entries, is not weighted. Metal tints the highlight (POV-Ray's metallic: the pigment,
// towards white at grazing incidence); diffuse Albedo / Metal keeps the diffuse term Albedo.
#macro Povscan_Sheet_Texture(Albedo, Specular, Roughness, Metal, Reflection)
texture {
  function { Povscan_Sheet(x, y, z) }
  texture_map {
    [0 pigment { rgb 0 }
       finish { ambient 0 emission 0 diffuse 0 specular 0 phong 0 reflection Reflection }]
    [1 pigment { rgb Metal }
       finish { ambient 0 emission 0 diffuse Albedo / Metal brilliance 1
                specular Specular roughness Roughness metallic 1 phong 0 reflection Reflection }]
  }
  transform { Povscan_ProbeToPov }
}
#end

// Povscan_Sheet_Texture_Albedo: Povscan_Sheet_Texture with the lit entry's albedo varying over the
// part (docs/materials.md, "Albedo textures"): Pattern(x, y, z) in POV-Ray coordinates, fixed to
// the part (the entry's pigment undoes the texture's probe transform), lies in [0.25, 0.75] and
// the pigment is Metal x (1 + Contrast t), t = 4 (Pattern - 0.5) in [-1, 1], so the diffuse term
// is Albedo (1 + Contrast t). A dielectric's highlight (Metal = 1) stays untinted: metallic only
// for Metal < 1, where it follows the texture too.
#macro Povscan_Sheet_Texture_Albedo(Albedo, Specular, Roughness, Metal, Reflection, Pattern, Contrast)
texture {
  function { Povscan_Sheet(x, y, z) }
  texture_map {
    [0 pigment { rgb 0 }
       finish { ambient 0 emission 0 diffuse 0 specular 0 phong 0 reflection Reflection }]
    [1 pigment { function { Pattern(x, y, z) }
                 color_map { [0.25 rgb Metal * (1 - Contrast)] [0.75 rgb Metal * (1 + Contrast)] }
                 transform { Povscan_ProbeToPov inverse } }
       finish { ambient 0 emission 0 diffuse Albedo / Metal brilliance 1
                specular Specular roughness Roughness #if (Metal < 1) metallic 1 #end phong 0
                reflection Reflection }]
  }
  transform { Povscan_ProbeToPov }
}
#end
