// One work-item per (sensor, light) pair of a block: the unit-flux direct irradiance
//   E = 1/(4 pi) * max(0, n . w) / d^2 * V
// with V from a shadow ray from the sensor toward the light over (tnear, d * (1 - 1e-4)), the
// same segment convention as estimator_direct. Dimension 0 runs over sensors so that
// neighbouring work-items share a light (coherent rays, coalesced writes on GPUs).

#define ILP_INV_4PI 0.0795774715459476678f
#define ILP_TFAR_SCALE (1.0f - 1e-4f)

__kernel void contribution(__global const float4* nodes, uint node_count,
                           __global const float4* tris,
                           __global const float4* sensors,  // position, normal per sensor
                           uint sensor_first, uint sensor_count,
                           __global const float4* lights, uint light_count,
                           float tnear,
                           __global float* out) {             // [light][sensor][3]
    uint s = (uint)get_global_id(0);
    uint l = (uint)get_global_id(1);
    if (s >= sensor_count || l >= light_count) return;
    float3 p = sensors[2u * (sensor_first + s)].xyz;
    float3 n = sensors[2u * (sensor_first + s) + 1u].xyz;
    float3 w = lights[l].xyz - p;
    float n_dot_w = dot(n, w);
    float e = 0.0f;
    // Back-facing pairs (and lights in the sensor's plane) are exactly 0: skip the ray.
    if (n_dot_w > 0.0f) {
        float d2 = dot(w, w);
        float d = sqrt(d2);
        if (!occluded(nodes, node_count, tris, p, w / d, tnear, d * ILP_TFAR_SCALE))
            e = ILP_INV_4PI * n_dot_w / (d2 * d);
    }
    size_t o = ((size_t)l * sensor_count + s) * 3u;
    out[o] = e;
    out[o + 1u] = e;
    out[o + 2u] = e;
}
