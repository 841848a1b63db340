// orbit.pov -- rowtrace's built-in `orbit` for POV-Ray 3.7: whitted.pov animated.
// Render with +KFI1 +KFF240 (frame_number runs 1..240): the camera circles the spheres
// once in 240 frames, the small blue sphere bounces four times, the main light swings
// across and back. rowtrace keys the same curves (exactly at its keys, Catmull-Rom or
// linear between them), so the frames agree to within a fraction of a pixel.
// Derived from whitted.pov:
// 5 spheres (2 mirrors, 1 glass ior 1.5, 2 diffuse+phong) over a large
// checkered ground quad (two triangles), 2 point lights with hard shadows.
// POV-Ray is LEFT-handed: +x right, +y up, +z away from the camera.
// The exact numbers are repeated in docs/whitted.md.
#version 3.7;

global_settings {
  assumed_gamma 1.0        // linear working colour space
  max_trace_level 5        // primary ray = level 1; at most 4 secondary bounces
  adc_bailout 0            // no adaptive depth cut-off: only max_trace_level limits recursion
  ambient_light rgb <1,1,1>
}

// ---- camera: pinhole, vertical FOV 45 deg, square pixels at any aspect ----
#declare VFOV   = 45;
#declare Aspect = image_width / image_height;
#declare Frames = 240;
#declare Turn = 360 * (frame_number - 1) / Frames;
camera {
  perspective
  location <0, 3.5, 3> + vrotate(<0, 0, -10>, <0, Turn, 0>)
  look_at  <0, 0.8, 3>
  right    x*Aspect
  up       y
  angle    2*degrees(atan(tan(radians(VFOV/2))*Aspect))   // horizontal FOV
}

background { rgb <0.30, 0.50, 0.80> }   // colour of rays that miss everything

// ---- lights: point lights, no fall-off, hard shadows ----
#declare Swing = (frame_number <= 120 ? (frame_number - 1) / 119 : (Frames - frame_number) / 120);
light_source { <-10, 15, -10> + Swing * <20, 0, 6> color rgb <0.80, 0.80, 0.80> }
light_source { < 12, 10,  -4> color rgb <0.50, 0.50, 0.50> }

// ---- ground: 100 x 100 quad at y=0 as two triangles, 1-unit checker ----
mesh {
  triangle { <-50, 0, -50>, < 50, 0, -50>, < 50, 0, 50> }
  triangle { <-50, 0, -50>, < 50, 0,  50>, <-50, 0, 50> }
  texture {
    pigment { checker rgb <0.90, 0.90, 0.90> rgb <0.10, 0.10, 0.10> }  // cell size 1
    finish  { ambient 0.10 diffuse 0.80 specular 0 phong 0 reflection 0 }
  }
}

// ---- S1, S2: mirror-like reflective spheres ----
sphere { <-2.2, 1.2, 3.0>, 1.2
  pigment { rgb <0.90, 0.90, 0.90> }
  finish  { ambient 0 diffuse 0.05 phong 1.0 phong_size 200 reflection 0.90 }
}
sphere { < 2.1, 1.0, 4.5>, 1.0
  pigment { rgb <0.95, 0.80, 0.50> }
  finish  { ambient 0 diffuse 0.05 phong 1.0 phong_size 200 reflection rgb <0.90, 0.75, 0.45> }
}

// ---- S3: glass sphere, ior 1.5 ----
sphere { < 0.0, 1.0, 1.0>, 1.0
  pigment  { rgbf <1, 1, 1, 1> }        // fully transmitting (filter 1), colourless
  finish   { ambient 0 diffuse 0 phong 1.0 phong_size 200 reflection 0.10 }
  interior { ior 1.5 }
}

// ---- S4, S5: diffuse spheres with phong highlights ----
sphere { < 0.6, 0.7, 6.5>, 0.7
  pigment { rgb <0.80, 0.10, 0.10> }
  finish  { ambient 0.10 diffuse 0.70 phong 0.8 phong_size 60 reflection 0 }
}
#declare Bounce = 1.5 * abs(sin(4 * pi * (frame_number - 1) / Frames));
sphere { < 3.2, 0.6 + Bounce, 1.5>, 0.6
  pigment { rgb <0.10, 0.30, 0.90> }
  finish  { ambient 0.10 diffuse 0.70 phong 0.8 phong_size 60 reflection 0 }
}
