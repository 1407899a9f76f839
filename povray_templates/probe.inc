// The probe: an OpenCV-convention pinhole camera and the laser sheet.

// Povscan_Camera: a perspective camera given by explicit vectors, so that
// ray(pixel u, v) = Dir + (u'/W - 0.5) Right + (0.5 - v'/H) Up with u' = u + 0.5 (OpenCV pixel
// centres). scene_gen/pov_writer.cc computes the vectors from the intrinsics.
#macro Povscan_Camera(Loc, Dir, Right, Up)
camera { perspective location Loc direction Dir right Right up Up }
#end

// Povscan_Mesh_Camera: a camera with lens distortion. mesh_camera distribution 0 traces image
// pixel (x, y) from the centroid of face y * width + x of Mesh along that face's normal; the mesh
// (scene_gen LensMeshInclude, in the camera frame) holds each pixel's exact ray, and CamToPov
// places it. Location and direction stay at their defaults: no offset along the normal, no flip.
#macro Povscan_Mesh_Camera(Mesh, CamToPov)
camera { mesh_camera { 1 0 mesh { Mesh transform { CamToPov } } } }
#end

// Povscan_Laser_Light: the laser origin O as a point light that casts real shadows. Its colour
// carries the laser power; the sheet's shape is in the pigment below.
#macro Povscan_Laser_Light(Origin, Power)
light_source { Origin color rgb Power }
#end

// Povscan_Laser_Pigment: the sheet's irradiance pattern, evaluated in the probe frame P
// (ProbeToPov maps P to POV coordinates): a Gaussian across the sheet (y_P) of sigma Sigma mm,
// a 1/r fall-off along the fan (normalised to 1 at RMin), cut to |x| <= z tan(fan).
#macro Povscan_Laser_Pigment(Sigma, TanFan, RMin, ProbeToPov)
pigment {
  function {
    min(1, RMin / sqrt(x*x + y*y + z*z)) * exp(-(y*y) / (2*Sigma*Sigma)) * ((abs(x) <= z*TanFan) & (z > 0))
  }
  color_map { [0 rgb 0] [1 rgb 1] }
  transform { ProbeToPov }
}
#end

// Povscan_Laser_Sheet: the same irradiance pattern as a function of the probe frame's x, y, z,
// for materials that are not Lambertian (materials.inc, Povscan_Sheet_Texture).
#macro Povscan_Laser_Sheet(Sigma, TanFan, RMin)
function {
  min(1, RMin / sqrt(x*x + y*y + z*z)) * exp(-(y*y) / (2*Sigma*Sigma)) * ((abs(x) <= z*TanFan) & (z > 0))
}
#end
