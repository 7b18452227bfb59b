#include "render/vtk/exact_raycast_glsl.h"

// The texture layout, the uniforms and the table rows' indices (HD_ROW_*, HD_Z_OPERAND, defined
// before these declarations by layoutGlsl()) are gpu_layout.h's: pack() fills the texture by the same
// tables. The camera uniforms are in voxel coordinates of the operand field, relative to the volume's
// centre hd_C.
//
// Precision (float here, double on the CPU): a ray is parametrised by s, the distance in mm from its
// entry into the voxel box, and starts at its entry point hd_o = P0 (voxel coordinates), which is
// computed from a point of the ray near the volume's centre (not from the far eye), so a sample's
// position carries the rounding of numbers of the volume's size (~1e-5 voxel for 256 voxels), not of
// the eye distance. Every plane crossing gets its kink sample (max operators) even where float
// rounding puts it exactly on a step boundary (a zero-length piece), where the CPU takes it too.

namespace hdrvr::vtkglsl {

const char* const kDeclarations = R"GLSL(
vec4 hd_result = vec4(0.0, 0.0, 0.0, 1.0);

float hd_vox(int i, int j, int k) { return texelFetch(in_volume[0], ivec3(i + 1, j + 1, k + 1), 0).r; }

// Trilinear, clamped to the voxel centres (CpuRaycaster's Grid::sample). hd_hwTrilinear: one filtered
// fetch (GL_LINEAR; clamping first keeps every tap inside the block and its border copy); otherwise
// eight texelFetch taps interpolated in the CPU's order.
float hd_sample(vec3 p, int zoff) {
  vec3 n1 = hd_dims - vec3(1.0);
  p = clamp(p, vec3(0.0), n1);
#if HD_HW_TRILINEAR
  return texture(in_volume[0], (p + vec3(1.5, 1.5, 1.5 + float(zoff))) / hd_texDims).r;
#else
  ivec3 a = ivec3(p);
  ivec3 b = min(a + ivec3(1), ivec3(n1));
  vec3 f = p - vec3(a);
  int za = a.z + zoff, zb = b.z + zoff;
  float d000 = hd_vox(a.x, a.y, za), d100 = hd_vox(b.x, a.y, za);
  float d010 = hd_vox(a.x, b.y, za), d110 = hd_vox(b.x, b.y, za);
  float d001 = hd_vox(a.x, a.y, zb), d101 = hd_vox(b.x, a.y, zb);
  float d011 = hd_vox(a.x, b.y, zb), d111 = hd_vox(b.x, b.y, zb);
  float c00 = d000 + f.x * (d100 - d000);
  float c10 = d010 + f.x * (d110 - d010);
  float c01 = d001 + f.x * (d101 - d001);
  float c11 = d011 + f.x * (d111 - d011);
  float c0 = c00 + f.y * (c10 - c00), c1 = c01 + f.y * (c11 - c01);
  return c0 + f.z * (c1 - c0);
#endif
}

// DerivedFields::isPaddingAt: the nearest voxel (coordinates clamped).
bool hd_isPad(vec3 p) {
  ivec3 i = clamp(ivec3(floor(p + vec3(0.5))), ivec3(0), ivec3(hd_dims) - ivec3(1));
  return hd_vox(i.x, i.y, i.z + hd_zM) > 0.5;
}

// Linear index L of the table area: x = L mod 2^sx, y = (L >> sx) mod 2^sy, z = zT + (L >> (sx + sy));
// shifts and masks only (integer division is scalarised on SIMD rasterisers such as llvmpipe).
float hd_lin(int L) {
  return texelFetch(in_volume[0], ivec3(L & hd_maskX, (L >> hd_shiftX) & hd_maskY, hd_zT + (L >> hd_shiftXY)), 0).r;
}
float hd_tab(int row, int i) { return hd_lin(row * hd_N + i); }

// x − x_i for the node x_i = x0 + i·dx, held as two floats (rows HD_ROW_X_HI, HD_ROW_X_LO) so that neither the rounding
// of x0 + i·dx nor that of (x − x0) / dx (ulp ≈ 5e-4 cell at node 4095) enters.
float hd_fromNode(float x, int i) { return (x - hd_tab(HD_ROW_X_HI, i)) - hd_tab(HD_ROW_X_LO, i); }

// Table1D::at of the quantity (row 0, on the nodes of rows 13, 14), with the CPU's (double) sign:
// positive iff a node it interpolates with non-zero weight is positive (float rounding cannot turn a
// tiny q into 0). The cell and the side of its node are decided on the exact node positions: u's
// rounding (~5e-4 cell at node 4095) would otherwise pick focus or context (focus+context switches
// where q turns positive) for values that close to a node differently from the CPU.
float hd_atPos(float x, out bool pos) {
  float dx = hd_dx;
  float u = (x - hd_x0) / dx;
  float last = float(hd_N - 1);
  if (!(u > 0.0)) { float y = hd_tab(HD_ROW_Q, 0); pos = y > 0.0; return y; }
  if (u >= last) { float y = hd_tab(HD_ROW_Q, hd_N - 1); pos = y > 0.0; return y; }
  int i = int(u);
#if HD_CONTEXT
  if (i + 1 < hd_N - 1 && hd_fromNode(x, i + 1) >= 0.0) ++i;
  else if (i > 0 && hd_fromNode(x, i) < 0.0) --i;
  float r = hd_fromNode(x, i);
  float f = clamp(r / dx, 0.0, 1.0);
#else  // the sign is not used without context: no exact nodes needed
  float f = u - float(i), r = f;
#endif
  float y0 = hd_tab(HD_ROW_Q, i), y1 = hd_tab(HD_ROW_Q, i + 1);
  pos = y0 > 0.0 || (r > 0.0 && y1 > 0.0);
  return max(0.0, y0 + f * (y1 - y0));
}

// Table1D::at.
float hd_at(int row, float x0, float dx, float x) {
  float u = (x - x0) / dx;
  if (!(u > 0.0)) return hd_tab(row, 0);
  float last = float(hd_N - 1);
  if (u >= last) return hd_tab(row, hd_N - 1);
  int i = int(u);
  float f = u - float(i);
  float y0 = hd_tab(row, i);
  return y0 + f * (hd_tab(row, i + 1) - y0);
}

// IntegralTable::mean over the value grid for rows rq (integrand), rq+1, rq+2 (antiderivative at the
// nodes, hi + lo floats). Within one cell (or beyond one end) the mean of the linear integrand is its
// value at the midpoint; across cells: the partial cells at both ends plus the node-to-node difference
// of the antiderivative, so no difference of two large floats is taken over a short interval. Intervals under 1/32 cell take the midpoint value, as the CPU does under 1e-6 cell:
// the partial cells' lengths come from u = (x − x0)/dx, whose rounding (≤ 2.3e-4 cell on the CT head's
// 4096 nodes) would be a large part of so short an interval (an interval of one float ulp across a node
// came out 60 % high: 8.6 JND), while the midpoint value is off by at most |Δslope|·d/8 across a node
// (≤ 0.4 % of a cell's change of q). Reading exact node positions instead costs ~18 % of the
// pre-integrated DVR's time on llvmpipe.
float hd_mean(int rq, float a, float b) {
  float dx = hd_dx, x0 = hd_x0;
  float lo = min(a, b), hi = max(a, b);
  float d = hi - lo;
  float last = float(hd_N - 1);
  float ua = (lo - x0) / dx, ub = (hi - x0) / dx;
  bool same = d < 0.03125 * dx || (ua <= 0.0 && ub <= 0.0) || (ua >= last && ub >= last) ||
              (ua > 0.0 && ub < last && int(ua) == int(ub));
  if (same) return hd_at(rq, x0, dx, 0.5 * (lo + hi));
  float head, tail;
  int jA, jB;
  if (ua <= 0.0) {
    head = -ua * dx * hd_tab(rq, 0);
    jA = 0;
  } else {
    int i = int(ua);
    float q0 = hd_tab(rq, i), q1 = hd_tab(rq, i + 1);
    float len = (float(i + 1) - ua) * dx;  // x_{i+1} − lo
    head = len * (q1 - (q1 - q0) * 0.5 * (len / dx));
    jA = i + 1;
  }
  if (ub >= last) {
    tail = (ub - last) * dx * hd_tab(rq, hd_N - 1);
    jB = hd_N - 1;
  } else {
    int i = int(ub);
    float q0 = hd_tab(rq, i), q1 = hd_tab(rq, i + 1);
    float len = (ub - float(i)) * dx;  // hi − x_i
    tail = len * (q0 + (q1 - q0) * 0.5 * (len / dx));
    jB = i;
  }
  float mid = (hd_tab(rq + 1, jB) - hd_tab(rq + 1, jA)) + (hd_tab(rq + 2, jB) - hd_tab(rq + 2, jA));
  return (head + mid + tail) / d;
}

// 1 − exp(−x) without the cancellation of float exp near 1 (the CPU's −expm1(−x)).
float hd_oneMinusExp(float x) {
  if (x < 1e-2) return x * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0)))));
  return 1.0 - exp(-x);
}

#if HD_SHADE
// ShadeTable::at (render/shade_table.h): bilinear in (level, Phong factor) over hd_shadeNl × 33 nodes.
float hd_shadeAt(float lvl, float s) {
  float u = clamp(lvl, 0.0, float(hd_shadeNl - 1)), v = clamp(s, 0.0, 1.0) * 32.0;
  int i = min(int(u), hd_shadeNl - 2), j = min(int(v), 31);
  float fu = u - float(i), fv = v - float(j);
  int r0 = hd_shadeBase + i * 33 + j, r1 = r0 + 33;
  float a = hd_lin(r0) + fv * (hd_lin(r0 + 1) - hd_lin(r0));
  float b = hd_lin(r1) + fv * (hd_lin(r1 + 1) - hd_lin(r1));
  return a + fu * (b - a);
}
#endif

// Ray state shared by hd_piece and hd_castRay.
vec3 hd_o, hd_dv;  // entry point (voxel coordinates) and direction (voxels per mm)
float hd_T, hd_I, hd_wsum, hd_wa, hd_wb, hd_acc, hd_maxX, hd_xf;
bool hd_hit, hd_haveFront;
vec3 hd_tNext, hd_plane;  // the next plane's crossing (mm from the entry) and its index per axis
float hd_samples = 0.0, hd_skipped = 0.0;  // RenderResult::samples / skipped_samples of this ray

#if HD_SHADE
// CpuRaycaster's shadeAt: central differences of the value field at ±1 voxel, headlight, two-sided;
// |n·d| = |Σ Δ_d·dv_d| / |(Δ_d / spacing_d)| with Δ_d the half difference along voxel axis d (the axes
// are orthonormal, so the world frame drops out).
float hd_shade(vec3 p, float lvl) {
  vec3 g = 0.5 * vec3(hd_sample(p + vec3(1.0, 0.0, 0.0), hd_zV) - hd_sample(p - vec3(1.0, 0.0, 0.0), hd_zV),
                      hd_sample(p + vec3(0.0, 1.0, 0.0), hd_zV) - hd_sample(p - vec3(0.0, 1.0, 0.0), hd_zV),
                      hd_sample(p + vec3(0.0, 0.0, 1.0), hd_zV) - hd_sample(p - vec3(0.0, 0.0, 1.0), hd_zV));
  float len = length(g / hd_spacing);
  if (!(len > 0.0)) return 1.0;
  float nl = abs(dot(g, hd_dv)) / len;
  float f = min(1.0, hd_ambient + hd_diffuse * nl + hd_specular * pow(nl, hd_shininess));
  return hd_shadeAt(hd_at(HD_ROW_LEVEL, hd_x0, hd_dx, lvl), f);
}
#endif

// CpuRaycaster's syncPlanes: the next plane through voxel centres along each axis after tt (mm from the
// entry). Crossings are computed from the plane's index each time (not accumulated, which drifts).
void hd_syncPlanes(float tt) {
  for (int d = 0; d < 3; ++d) {
    if (HD_SPLIT == 0 || abs(hd_dv[d]) < 1e-12 || hd_dims[d] < 1.5) {
      hd_tNext[d] = 1e30;
      continue;
    }
    float pd = hd_o[d] + tt * hd_dv[d];
    hd_plane[d] = hd_dv[d] > 0.0 ? floor(pd) + 1.0 : ceil(pd) - 1.0;
    hd_tNext[d] = (hd_plane[d] - hd_o[d]) / hd_dv[d];
  }
}

// One piece [a, b] of a step (CpuRaycaster's piece): true when the ray terminates early.
bool hd_piece(float a, float b, bool planeAtB) {
  float ds = b - a;
  vec3 p = hd_o + (0.5 * (a + b)) * hd_dv;
#if HD_PADDING
  bool pad = hd_isPad(p);
#else
  const bool pad = false;
#endif
  hd_samples += 1.0;
#if HD_KIND == 2
  if (!pad) {
    float xv = hd_sample(p, HD_Z_OPERAND);
    if (planeAtB) {  // the kink between cells
      xv = max(xv, hd_sample(hd_o + b * hd_dv, HD_Z_OPERAND));
      hd_samples += 1.0;
    }
    if (!hd_hit || xv > hd_maxX) hd_maxX = xv;
    hd_hit = true;
  }
  return false;
#else
  float q = 0.0, qa = 0.0, qb = 0.0;
  float xmid = 0.0;
#if HD_PREINT
  if (!hd_haveFront) hd_xf = hd_sample(hd_o + a * hd_dv, HD_Z_OPERAND);
  float xb = hd_sample(hd_o + b * hd_dv, HD_Z_OPERAND);
  if (!pad) {
    xmid = 0.5 * (hd_xf + xb);
    q = hd_mean(HD_ROW_Q, hd_xf, xb);
#if HD_CHROMA
    if (q > 0.0) {
      qa = hd_mean(HD_ROW_QA, hd_xf, xb) / q;
      qb = hd_mean(HD_ROW_QB, hd_xf, xb) / q;
    }
#endif
  }
  hd_xf = xb;
  hd_haveFront = true;
#else
  if (!pad) {
    float xm = hd_sample(p, HD_Z_OPERAND);
    xmid = xm;
    bool pos;
    q = hd_atPos(xm, pos);
#if HD_CONTEXT
    if (!pos) q = hd_at(HD_ROW_CONTEXT, hd_gx0, hd_gdx, hd_sample(p, hd_zG));
#endif
#if HD_CHROMA
    qa = hd_at(HD_ROW_A, hd_x0, hd_dx, xm);
    qb = hd_at(HD_ROW_B, hd_x0, hd_dx, xm);
#endif
  }
#endif
  if (!(q > 0.0)) return false;
#if HD_SHADE
  float m = hd_shade(p, xmid);
#else
  const float m = 1.0;
#endif
#if HD_KIND == 0
  float alpha = hd_oneMinusExp(q * ds);
  float wgt = hd_T * alpha * m;
  hd_I += wgt;
  hd_T *= 1.0 - alpha;
#else
  float wgt = q * ds * m;
  hd_acc += wgt;
#endif
  hd_wsum += wgt;
  hd_wa += wgt * qa;
  hd_wb += wgt * qb;
  return HD_KIND == 0 && hd_T < hd_eps;
#endif
}

#if HD_KIND == 2
// Max: the value at a cut end of the ray's segment (s, mm from the entry), which is part of the kept
// closed segment (CpuRaycaster's castTile).
void hd_cutEndSample(float s) {
  vec3 p = hd_o + s * hd_dv;
  hd_samples += 1.0;
#if HD_PADDING
  if (hd_isPad(p)) return;
#endif
  float xv = hd_sample(p, HD_Z_OPERAND);
  if (!hd_hit || xv > hd_maxX) hd_maxX = xv;
  hd_hit = true;
}
#endif

void hd_castRay() {
  float W = hd_size.x, H = hd_size.y;
  // Pixel centres; CPU rows run downwards. hd_mirror: the volume's axes are left-handed, so VTK's
  // (right-handed) camera in the volume's frame sees the image mirrored left to right.
  float px = hd_mirror != 0 ? W - gl_FragCoord.x : gl_FragCoord.x, py = H - gl_FragCoord.y;
  float u = (2.0 * px / W - 1.0) * (W / H);
  float v = 1.0 - 2.0 * py / H;
  // A point of the ray near the volume's centre (relative to hd_C) and the direction: perspective rays
  // leave the eye E = C − hd_D·F, so the one through (u, v) meets the plane through C ⊥ F at
  // C + hd_D·(u·R + v·U).
  vec3 w = u * hd_R + v * hd_U;
  vec3 o, dv;
  if (hd_persp != 0) {
    o = hd_D * w;
    dv = (hd_F + w) / sqrt(1.0 + (u * hd_t) * (u * hd_t) + (v * hd_t) * (v * hd_t));
  } else {
    o = w;
    dv = hd_F;
  }
  hd_dv = dv;
  hd_result = vec4(0.0, 0.0, 0.0, 1.0);
  // Slab intersection with the voxel box [−0.5, n − 0.5], i.e. [−n/2, n/2] about the centre. The eye
  // is outside the volume's bounding sphere (CameraRig), so the CPU's clip at t ≥ 0 never cuts.
  float t0 = -3.0e38, t1 = 3.0e38;
  bool miss = false;
  for (int d = 0; d < 3; ++d) {
    float hb = 0.5 * hd_dims[d];
    if (abs(dv[d]) < 1e-30) {
      if (o[d] < -hb || o[d] > hb) miss = true;
      continue;
    }
    float ta = (-hb - o[d]) / dv[d], tb = (hb - o[d]) / dv[d];
    if (ta > tb) { float s = ta; ta = tb; tb = s; }
    t0 = max(t0, ta);
    t1 = min(t1, tb);
  }
  // Cuts (render/cuts.h) narrow the segment in the same parameter, as CpuRaycaster's clipRayInterval.
  bool cutA = false, cutB = false;
  for (int i = 0; i < hd_nCuts; ++i) {
    float nd = dot(hd_cuts[i].xyz, dv), rest = hd_cuts[i].w - dot(hd_cuts[i].xyz, o);
    if (nd == 0.0) {
      if (rest > 0.0) miss = true;
      continue;
    }
    float tc = rest / nd;
    if (nd > 0.0) {
      if (tc > t0) { t0 = tc; cutA = true; }
    } else if (tc < t1) {
      t1 = tc;
      cutB = true;
    }
  }
  if (miss || !(t1 > t0)) return;
  hd_o = (o + t0 * dv) + hd_C;  // the entry point; from here on s = mm from the entry
  float len = t1 - t0;
  t0 = 0.0;
  t1 = len;
  float h = hd_h;
  int nSeg = max(1, int(ceil(len / h - 1e-5)));
  hd_T = 1.0; hd_I = 0.0; hd_wsum = 0.0; hd_wa = 0.0; hd_wb = 0.0; hd_acc = 0.0;
  hd_maxX = 0.0; hd_xf = 0.0;
  hd_hit = false; hd_haveFront = false;
  hd_syncPlanes(t0);
  int B = hd_block;
  ivec3 nc = ivec3(hd_cells);
  float tCheck = -3.0e38;
  bool done = false;
  for (int k = 0; k < nSeg && !done; ++k) {
    float ta = t0 + float(k) * h;
    float tb = min(t0 + float(k + 1) * h, t1);
#if HD_SKIP
    if (ta >= tCheck) {
      // Macro cells, checked once per cell on entering it (CpuRaycaster), the skip's floor as the CPU's:
      // float rounding of te can at worst skip a sliver of that size past the cell (a margin here
      // made the GPU skip a step less on ~2 % of the synthetic head's cells, where te falls within
      // 1e-3 step of a step boundary, and its sample counts differ from the CPU's).
      vec3 pa = hd_o + ta * dv;
      ivec3 c = clamp(ivec3(floor((pa + vec3(0.5)) / float(B))), ivec3(0), nc - ivec3(1));
      float cv = hd_lin(hd_cellBase + (c.z * nc.y + c.y) * nc.x + c.x);
#if HD_KIND == 2
      bool empty = hd_hit && cv <= hd_maxX;
#else
      bool empty = cv > 0.5;
#endif
      float te = 3.0e38;
      for (int d = 0; d < 3; ++d) {
        if (abs(dv[d]) < 1e-30) continue;
        float plane = dv[d] > 0.0 ? float((c[d] + 1) * B) - 0.5 : float(c[d] * B) - 0.5;
        te = min(te, ta + (plane - pa[d]) / dv[d]);
      }
      if (!empty) tCheck = te;
      if (empty) {
        int kNew = int(floor(te / h));
        if (kNew > k) {
          hd_skipped += float(min(kNew, nSeg) - k);
          k = kNew - 1;
          hd_haveFront = false;
          hd_syncPlanes(t0 + float(kNew) * h);
          continue;
        }
      }
    }
#endif
    float a = ta;
#if HD_SPLIT
    // Cut the step where it crosses planes through voxel centres (trilinear's kinks).
    for (int guard = 0; guard < 256; ++guard) {
      int axis = 0;
      if (hd_tNext[1] < hd_tNext[axis]) axis = 1;
      if (hd_tNext[2] < hd_tNext[axis]) axis = 2;
      float tn = hd_tNext[axis];
      // The CPU cuts when the plane is 1e-9·h before the step's end and drops pieces shorter than
      // that; below float resolution here, so cut whenever it is before and drop only empty pieces
      // (a kink sample must not be lost to a coarser float threshold).
      if (!(tn < tb)) break;
      float b = max(a, tn);
      hd_plane[axis] += hd_dv[axis] > 0.0 ? 1.0 : -1.0;
      hd_tNext[axis] = (hd_plane[axis] - hd_o[axis]) / hd_dv[axis];
#if HD_KIND == 2
      // Max: every crossing keeps its kink sample, also where float rounding puts it on the step's
      // start (a zero-length piece, whose midpoint sample is then the kink itself; no branch, which a
      // SIMD rasteriser would pay for on every crossing).
      hd_piece(a, b, true);
#else
      if (b - a > 0.0 && hd_piece(a, b, true)) {
        done = true;
        break;
      }
#endif
      a = b;
    }
    if (done) break;
#endif
    if (hd_piece(a, tb, false)) done = true;
  }
#if HD_KIND == 2
  if (cutA) hd_cutEndSample(0.0);
  if (cutB) hd_cutEndSample(len);
#endif
#if HD_KIND == 0
  hd_result.r = hd_I;
#elif HD_KIND == 1
  hd_result.r = hd_acc;
#else
  hd_result.r = hd_hit ? hd_maxX : 0.0;
  hd_result.g = hd_hit ? 1.0 : 0.0;
#endif
#if HD_CHROMA && HD_KIND != 2
  if (hd_wsum > 0.0) {
    hd_result.g = hd_wa / hd_wsum;
    hd_result.b = hd_wb / hd_wsum;
  }
#endif
}
)GLSL";

const char* const kCastRay = R"GLSL(
  hd_castRay();
  g_exit = true;
)GLSL";

const char* const kWriteResult = R"GLSL(
  gl_FragData[0] = hd_result;
  gl_FragData[1] = vec4(hd_samples, hd_skipped, 0.0, 1.0);
)GLSL";

}  // namespace hdrvr::vtkglsl
