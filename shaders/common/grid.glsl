// The pixel an invocation of a 2D pass works on, and whether it lies inside the image: passes
// dispatch whole work groups (ComputeProgram::dispatchCovering) and test their bounds.
ivec2 invocationPixel() { return ivec2(gl_GlobalInvocationID.xy); }
bool insideImage(ivec2 p, ivec2 size) { return all(lessThan(p, size)); }
