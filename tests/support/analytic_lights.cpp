#include "tests/support/analytic_lights.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include "strata/core/random.h"
#include "strata/lights/sphere_light.h"
#include "tests/support/stats.h"

namespace strata::test {

Chi2Budget::Chi2Budget(double alpha, std::initializer_list<std::string_view> cases)
    : cases_(cases), perCase_(sidakAlpha(alpha, int(cases_.size()))) {}

double Chi2Budget::caseAlpha(std::string_view name) const {
  if (std::find(cases_.begin(), cases_.end(), name) == cases_.end())
    ADD_FAILURE() << "χ² case \"" << name << "\" is not in its file's budget";
  return perCase_;
}

std::unique_ptr<Light> makeLight(const LightDesc& d, TriangleSampling mode) {
  if (d.shape == LightDesc::Shape::Triangle)
    return std::make_unique<TriangleLight>(d.p0, d.p1, d.p2, d.material, mode);
  return std::make_unique<SphereLight>(d.center, d.radius, d.material);
}

LightSampleContext at(const Vec3& ref) { return {ref, Vec3(0, 0, 1)}; }

Vec3 toWorld(double x, double y, double z) {
  // In-plane turn by 25° about y, then Rodrigues' rotation by 111° about (0.1, 0.8, 0.5).
  const double t = 25 * M_PI / 180;
  const double px = x * std::cos(t) - z * std::sin(t), pz = x * std::sin(t) + z * std::cos(t);
  const double v[3] = {px, y, pz};
  const double n = std::sqrt(0.01 + 0.64 + 0.25), k[3] = {0.1 / n, 0.8 / n, 0.5 / n};
  const double a = 111 * M_PI / 180, c = std::cos(a), sn = std::sin(a);
  const double kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
  const double kx[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2],
                        k[0] * v[1] - k[1] * v[0]};
  double r[3];
  for (int i = 0; i < 3; ++i) r[i] = v[i] * c + kx[i] * sn + k[i] * kv * (1 - c);
  return {float(r[0]), float(r[1]), float(r[2])};
}

LightDesc bigTriangle() {
  LightDesc l{};
  l.shape = LightDesc::Shape::Triangle;
  l.p0 = toWorld(-1, 0, -1);
  l.p1 = toWorld(1, 0, -1);
  l.p2 = toWorld(0, 0, 1);
  l.material.emission = {2, 3, 4};
  l.area = 0.5f * length(cross(l.p1 - l.p0, l.p2 - l.p0));
  return l;
}

LightDesc triangleLight(Vec3 p0, Vec3 p1, Vec3 p2) {
  LightDesc l = bigTriangle();
  l.p0 = p0;
  l.p1 = p1;
  l.p2 = p2;
  l.area = 0.5f * length(cross(p1 - p0, p2 - p0));
  return l;
}

LightDesc sphereLight(Vec3 center, float radius) {
  LightDesc l{};
  l.shape = LightDesc::Shape::Sphere;
  l.center = center;
  l.radius = radius;
  l.material.emission = {5, 5, 5};
  l.area = 4 * kPi * radius * radius;
  return l;
}

Vec3 triangleNormal(const LightDesc& l) { return normalize(cross(l.p1 - l.p0, l.p2 - l.p0)); }

std::optional<double> hitTriangle(const LightDesc& l, const Vec3& o, const Vec3& w) {
  const double e1[3] = {double(l.p1.x) - l.p0.x, double(l.p1.y) - l.p0.y, double(l.p1.z) - l.p0.z};
  const double e2[3] = {double(l.p2.x) - l.p0.x, double(l.p2.y) - l.p0.y, double(l.p2.z) - l.p0.z};
  const double d[3] = {w.x, w.y, w.z};
  const double s[3] = {double(o.x) - l.p0.x, double(o.y) - l.p0.y, double(o.z) - l.p0.z};
  auto crossD = [](const double* a, const double* b, double* r) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
  };
  auto dotD = [](const double* a, const double* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  double p[3], q[3];
  crossD(d, e2, p);
  const double det = dotD(e1, p);
  if (det == 0) return std::nullopt;
  const double u = dotD(s, p) / det;
  crossD(s, e1, q);
  const double v = dotD(d, q) / det;
  const double t = dotD(e2, q) / det;
  if (u < 0 || v < 0 || u + v > 1 || t <= 0) return std::nullopt;
  return t;
}

std::optional<double> hitSphere(const LightDesc& l, const Vec3& o, const Vec3& w) {
  const double oc[3] = {double(o.x) - l.center.x, double(o.y) - l.center.y,
                        double(o.z) - l.center.z};
  const double b = oc[0] * w.x + oc[1] * w.y + oc[2] * w.z;
  const double c = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - double(l.radius) * l.radius;
  const double disc = b * b - c;
  if (disc < 0) return std::nullopt;
  const double sq = std::sqrt(disc);
  // q-form avoids cancellation for a distant sphere: t₁t₂ = c.
  const double qq = -b - std::copysign(sq, b);
  double t0 = qq, t1 = qq != 0 ? c / qq : 0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > 0) return t0;
  if (t1 > 0) return t1;
  return std::nullopt;
}

std::optional<Vec3> pointOnLight(const LightDesc& l, const Vec3& o, const Vec3& w) {
  const std::optional<double> t =
      l.shape == LightDesc::Shape::Triangle ? hitTriangle(l, o, w) : hitSphere(l, o, w);
  if (!t) return std::nullopt;
  return Vec3(float(o.x + *t * w.x), float(o.y + *t * w.y), float(o.z + *t * w.z));
}

double pdfAlong(const LightDesc& l, const Light& light, const Vec3& ref, const Vec3& w) {
  const std::optional<Vec3> p = pointOnLight(l, ref, w);
  return p ? light.pdfLi(at(ref), w, *p) : 0.0;
}

D3 toD3(const Vec3& v) { return {v.x, v.y, v.z}; }
double solidAngle(const D3& p0, const D3& p1, const D3& p2, const Vec3& ref) {
  double a[3][3];
  const D3* p[3] = {&p0, &p1, &p2};
  for (int i = 0; i < 3; ++i) {
    const double v[3] = {(*p[i])[0] - ref.x, (*p[i])[1] - ref.y, (*p[i])[2] - ref.z};
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) a[i][k] = v[k] / len;
  }
  auto dotD = [](const double* x, const double* y) {
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
  };
  const double triple = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                        a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                        a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  const double denom = 1 + dotD(a[0], a[1]) + dotD(a[1], a[2]) + dotD(a[2], a[0]);
  return 2 * std::atan2(std::fabs(triple), denom);
}
double triangleSolidAngle(const LightDesc& l, const Vec3& ref) {
  return solidAngle(toD3(l.p0), toD3(l.p1), toD3(l.p2), ref);
}

double sphereOneMinusCos(const LightDesc& l, const Vec3& ref) {
  const double dx = double(l.center.x) - ref.x, dy = double(l.center.y) - ref.y,
               dz = double(l.center.z) - ref.z;
  const double s2 = double(l.radius) * l.radius / (dx * dx + dy * dy + dz * dz);
  return s2 / (1 + std::sqrt(1 - s2));
}

double sphereSolidAngle(const LightDesc& l, const Vec3& ref) {
  const double dx = double(l.center.x) - ref.x, dy = double(l.center.y) - ref.y,
               dz = double(l.center.z) - ref.z;
  if (dx * dx + dy * dy + dz * dz <= double(l.radius) * l.radius) return 4 * M_PI;  // inside
  return 2 * M_PI * sphereOneMinusCos(l, ref);
}

Silhouette silhouetteOf(const LightDesc& l, const Vec3& ref) {
  Silhouette s;
  if (l.shape == LightDesc::Shape::Triangle) {
    const Vec3 c[3] = {normalize(l.p0 - ref), normalize(l.p1 - ref), normalize(l.p2 - ref)};
    for (int i = 0; i < 3; ++i)
      s.arcs.push_back({c[i], c[(i + 1) % 3], normalize(cross(c[i], c[(i + 1) % 3]))});
  } else if (length(ref - l.center) > l.radius) {
    s.cone = true;
    s.axis = normalize(l.center - ref);
    s.cosMax = 1 - sphereOneMinusCos(l, ref);
  }
  return s;
}

SubcellAveragedPdf::SubcellAveragedPdf(std::function<double(const Vec3&)> pdf, const Chi2Options& o,
                                       Silhouette sil)
    : pdf_(std::move(pdf)),
      dz_(2.0 / (o.cosThetaBins * o.integrationResolution)),
      dphi_(2 * M_PI / (o.phiBins * o.integrationResolution)),
      sil_(std::move(sil)) {}

double SubcellAveragedPdf::operator()(const Vec3& w) const {
  const double z0 = -1 + std::floor((double(w.z) + 1) / dz_) * dz_;
  const double phi0 = std::floor(phiOf(w) / dphi_) * dphi_;
  return average(z0, z0 + dz_, phi0, phi0 + dphi_, 0, pdf_(w));
}

// Average of the pdf over the cell [z0, z1] × [p0, p1], whose midpoint value is `mid`: split in
// four while the silhouette may cross it, or while the pdf varies by more than 2 % over its
// corners (the midpoint rule underestimates a convex pdf such as Area sampling's near an edge).
double SubcellAveragedPdf::average(double z0, double z1, double p0, double p1, int depth,
                                   double mid) const {
  bool split = depth < kMaxDepth && mayCrossSilhouette(z0, z1, p0, p1);
  if (!split && mid > 0) {
    double lo = mid, hi = mid, corners = 0;
    for (double z : {z0, z1})
      for (double p : {p0, p1}) {
        const double v = pdf_(direction(z, p));
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        corners += 0.25 * v;
      }
    split = depth < kMaxSteepDepth && hi > 1.02 * lo;
    // (2 · midpoint + mean of the corners) / 3 is exact for a quadratic pdf over the cell.
    if (!split && lo > 0) return (2 * mid + corners) / 3;
  }
  if (!split) return mid;
  const double zm = 0.5 * (z0 + z1), pm = 0.5 * (p0 + p1);
  double sum = 0;
  for (const auto& [a0, a1] : {std::pair{z0, zm}, std::pair{zm, z1}})
    for (const auto& [b0, b1] : {std::pair{p0, pm}, std::pair{pm, p1}})
      sum += average(a0, a1, b0, b1, depth + 1, pdf_(direction(0.5 * (a0 + a1), 0.5 * (b0 + b1))));
  return 0.25 * sum;
}

// Whether the silhouette may pass through the cell [z0, z1] × [p0, p1]: its midpoint lies within
// 1.5 × the cell's angular radius of an edge arc or of the cone's rim. (Distance on the unit
// sphere bounds |n·w| and |axis·w − cos θ_max|: both change by at most the angle moved.)
bool SubcellAveragedPdf::mayCrossSilhouette(double z0, double z1, double p0, double p1) const {
  const double dtheta = std::acos(std::clamp(z0, -1.0, 1.0)) - std::acos(std::clamp(z1, -1.0, 1.0));
  const double rMax = (z0 <= 0 && z1 >= 0) ? 1.0 : std::sqrt(1 - std::min(z0 * z0, z1 * z1));
  const double reach = 1.5 * std::hypot(0.5 * dtheta, 0.5 * rMax * (p1 - p0));
  const Vec3 w = direction(0.5 * (z0 + z1), 0.5 * (p0 + p1));
  for (const Silhouette::Arc& arc : sil_.arcs) {
    if (std::fabs(dot(arc.n, w)) > reach) continue;
    // Near the great circle; is it near the arc? The foot of w on the circle lies between the
    // end points, or w is near an end point.
    const bool between =
        dot(cross(arc.a, w), arc.n) >= -reach && dot(cross(w, arc.b), arc.n) >= -reach;
    if (between || length(w - arc.a) <= reach || length(w - arc.b) <= reach) return true;
  }
  return sil_.cone && std::fabs(double(dot(sil_.axis, w)) - sil_.cosMax) <= reach;
}

double SubcellAveragedPdf::phiOf(const Vec3& w) {
  const double phi = std::atan2(double(w.y), double(w.x));
  return phi < 0 ? phi + 2 * M_PI : phi;
}
Vec3 SubcellAveragedPdf::direction(double z, double phi) {
  z = std::clamp(z, -1.0, 1.0);
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return Vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
}

Chi2Options coarseBins() {
  Chi2Options o;
  o.integrationResolution = 16;
  return o;
}

Chi2Options fineBins() {
  Chi2Options o;
  o.cosThetaBins = 100;
  o.phiBins = 300;
  o.integrationResolution = 16;
  return o;
}

std::function<std::optional<Vec3>(Point2)> directionsOf(const Light& light,
                                                        const LightSampleContext& ctx) {
  return [&light, ctx](Point2 u) -> std::optional<Vec3> {
    const std::optional<LightLiSample> s = light.sampleLi(ctx, u);
    if (!s) return std::nullopt;
    return s->wi;
  };
}

Chi2Result runChi2(const char* name, const LightDesc& l, const Vec3& ref, TriangleSampling mode,
                   const Chi2Options& o, bool averageSubcells) {
  const std::unique_ptr<Light> light = makeLight(l, mode);
  const std::function<double(const Vec3&)> pdf = [&](const Vec3& w) {
    return pdfAlong(l, *light, ref, w);
  };
  const Chi2Result r = chi2TestDirections(
      directionsOf(*light, at(ref)),
      averageSubcells
          ? std::function<double(const Vec3&)>(SubcellAveragedPdf(pdf, o, silhouetteOf(l, ref)))
          : pdf,
      o);
  std::printf("[chi2] %-34s %s\n", name, r.describe().c_str());
  return r;
}

void expectChi2Passes(const char* name, const Chi2Result& r, double caseAlpha) {
  EXPECT_TRUE(r.passes(caseAlpha)) << name << ": " << r.describe();
  // Every sample from a front-facing point succeeds, so the pdf integrates to 1.
  EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-4) << name << ": " << r.describe();
}

void expectChi2Passes(const char* name, const LightDesc& l, const Vec3& ref, TriangleSampling mode,
                      double caseAlpha, const Chi2Options& o, bool averageSubcells) {
  expectChi2Passes(name, runChi2(name, l, ref, mode, o, averageSubcells), caseAlpha);
}

void expectSampleConsistent(const LightDesc& l, const Light& light, const Vec3& ref,
                            const LightLiSample& s) {
  ASSERT_TRUE(std::isfinite(s.pdf) && s.pdf > 0) << s.pdf;
  const float pdf = light.pdfLi(at(ref), s.wi, s.pLight);
  EXPECT_NEAR(pdf, s.pdf, 1e-3f * s.pdf);
  EXPECT_FALSE(s.infinite) << "an area light's shadow ray ends at pLight";
  EXPECT_NEAR(length(s.wi), 1.0f, 1e-5f);
  const float distance = length(s.pLight - ref);
  const Vec3 back = ref + s.wi * distance;
  EXPECT_NEAR(length(back - s.pLight), 0.0f, 1e-5f * (distance + length(ref)))
      << "wi does not point at pLight";
  if (l.shape == LightDesc::Shape::Triangle) {
    const Vec3 n = triangleNormal(l);
    const float scale = length(l.p0) + length(l.p1) + length(l.p2);
    EXPECT_NEAR(dot(n, s.pLight - l.p0), 0.0f, 1e-5f * scale) << "p off the triangle's plane";
    // Inside: the three edge functions agree in sign with the normal.
    const Vec3 e[3] = {l.p1 - l.p0, l.p2 - l.p1, l.p0 - l.p2};
    const Vec3 v[3] = {l.p0, l.p1, l.p2};
    for (int i = 0; i < 3; ++i)
      EXPECT_GE(dot(cross(e[i], s.pLight - v[i]), n), -1e-5f * scale * scale)
          << "p outside edge " << i;
    EXPECT_EQ(s.L, l.emission());
    EXPECT_LT(dot(s.wi, n), 0.0f) << "a sample must see the emitting side";
    // The radiance NEE gets is the one a path hitting that point gets.
    EXPECT_EQ(light.L(n, Point2{0, 0}, -s.wi), s.L);
  } else {
    EXPECT_NEAR(length(s.pLight - l.center), l.radius, 1e-5f * (length(l.center) + l.radius));
    const bool inside = length(ref - l.center) <= l.radius;
    if (inside) {
      EXPECT_EQ(s.L, Color(0.0f)) << "the inside does not emit";
    } else {
      EXPECT_EQ(s.L, l.emission());
      EXPECT_LE(dot(s.wi, normalize(s.pLight - l.center)), 1e-3f)
          << "a sample from outside must be on the visible side";
    }
  }
}

void expectMeanInversePdfIsTheSolidAngle(const std::vector<SolidAngleCase>& cases, double alpha) {
  const double z = zThreshold(alpha, int(cases.size()));
  constexpr int kN = 200'000;
  for (const SolidAngleCase& c : cases) {
    const std::unique_ptr<Light> light = makeLight(c.light, c.mode);
    double sum = 0, sum2 = 0;
    for (int k = 0; k < kN; ++k) {
      RandomStream rs(31, 0, k);
      const std::optional<LightLiSample> s = light->sampleLi(at(c.ref), rs.get2D());
      const double x = s ? 1.0 / s->pdf : 0.0;
      sum += x;
      sum2 += x * x;
    }
    const double mean = sum / kN;
    const double sigma = std::sqrt(std::max(0.0, sum2 / kN - mean * mean) / (kN - 1));
    const double omega = c.light.shape == LightDesc::Shape::Triangle
                             ? triangleSolidAngle(c.light, c.ref)
                             : sphereSolidAngle(c.light, c.ref);
    // z·σ of the Monte Carlo estimate, plus 1e-5 relative for the float pdf: where 1/pdf is a
    // constant (spherical triangle, cone) σ is ~0 and only rounding is left.
    std::printf("[solid angle] %-28s E[1/pdf] = %.7g, Ω = %.7g, σ = %.3g\n", c.name, mean, omega,
                sigma);
    EXPECT_NEAR(mean, omega, z * sigma + 1e-5 * omega) << c.name;
  }
}

double frequencyChi2PValue(const std::vector<double>& count, const std::vector<double>& pmf,
                           const char* name) {
  const double draws = std::accumulate(count.begin(), count.end(), 0.0);
  std::vector<uint32_t> order(pmf.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return pmf[a] < pmf[b]; });
  double chi2 = 0, pooledExpected = 0, pooledObserved = 0;
  int cells = 0;
  auto addCell = [&] {
    const double d = pooledObserved - pooledExpected;
    chi2 += d * d / pooledExpected;
    ++cells;
    pooledExpected = pooledObserved = 0;
  };
  for (uint32_t i : order) {
    if (pmf[i] == 0) {
      if (count[i] > 0) ADD_FAILURE() << count[i] << " picks of light " << i << " with pmf 0";
      continue;
    }
    pooledExpected += draws * pmf[i];
    pooledObserved += count[i];
    if (pooledExpected >= 5) addCell();
  }
  if (pooledExpected > 0) addCell();
  const int dof = std::max(1, cells - 1);
  const double p = gammaQ(0.5 * dof, 0.5 * chi2);
  std::printf("[chi2] %-34s chi2 = %.2f, dof = %d, p = %.4g\n", name, chi2, dof, p);
  return p;
}

}  // namespace strata::test
