// Materials: a Lambertian workpiece. POV-Ray's diffuse term is albedo * (N.L) with brilliance 1.
#macro Povscan_Lambert_Finish(Albedo)
finish { ambient 0 emission 0 diffuse Albedo brilliance 1 specular 0 phong 0 reflection 0 }
#end
