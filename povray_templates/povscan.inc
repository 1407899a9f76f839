// povscan POV-Ray templates: the scene settings, the probe's camera and laser, the workpiece
// material. Every frame file includes this one. Coordinates arriving here are already in
// POV-Ray's left-handed frame (core/pov_frame.h does the one conversion).
#ifndef (Povscan_Inc_Temp)
#declare Povscan_Inc_Temp = version;
#version 3.7;

// Linear output: the image is the ideal irradiance, no gamma, no ambient, black background.
global_settings { assumed_gamma 1.0 ambient_light rgb 0 max_trace_level 5 }
background { rgb 0 }

#include "probe.inc"
#include "materials.inc"

#version Povscan_Inc_Temp;
#end
