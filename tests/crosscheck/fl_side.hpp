/*
 * fl_side.hpp - drive a fuzzylite 6 engine exported by `robutt-gen
 * export-fll` with the same Q4 environment that Robutt sees. The FLL file's
 * `# robutt-input` lines say how each input reads an object (the exporter
 * cannot write derived inputs in FLL); `# robutt-output` lines say which
 * outputs are circular. Shared by tests/crosscheck and bench/.
 */
#ifndef FL_SIDE_HPP
#define FL_SIDE_HPP

#include <fl/Headers.h>

#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rbx.h"

namespace flside {

struct Input {
    std::string name;
    int cls = 0, object = 0;
    std::string source;
    double min = 0, max = 0;
    fl::InputVariable *var = nullptr;
};

struct Output {
    std::string name;
    int index = 0;
    bool circular = false;
    double min = 0, max = 0;
    bool height = false;
    fl::OutputVariable *var = nullptr;
};

/* One active output set, as fuzzylite activated it. */
struct Active {
    std::string term;
    double degree;
    double a, b, c, d; /* trapezoid on fuzzylite's axis (a = b = c = d: a Constant) */
};

static inline std::map<std::string, std::string> kv(std::istringstream &ss)
{
    std::map<std::string, std::string> m;
    std::string tok;
    while (ss >> tok) {
        size_t eq = tok.find('=');
        if (eq != std::string::npos) {
            m[tok.substr(0, eq)] = tok.substr(eq + 1);
        }
    }
    return m;
}

class Engine {
public:
    std::unique_ptr<fl::Engine> eng;
    std::vector<Input> inputs;
    std::vector<Output> outputs;
    double min_activation = 0.0;
    std::vector<int> counts; /* objects per class the file was flattened for */

    explicit Engine(const std::string &path)
    {
        std::ifstream in(path);
        if (!in) {
            throw std::runtime_error(path + ":0: error: cannot read the FLL file");
        }
        std::stringstream all;
        all << in.rdbuf();
        std::istringstream lines(all.str());
        std::string line;
        while (std::getline(lines, line)) {
            std::istringstream ss(line);
            std::string hash, tag;
            ss >> hash >> tag;
            if (hash != "#") {
                continue;
            }
            if (tag == "robutt-input") {
                Input i;
                ss >> i.name;
                auto m = kv(ss);
                i.cls = std::stoi(m.at("class"));
                i.object = std::stoi(m.at("object"));
                i.source = m.at("source");
                i.min = std::stod(m.at("min"));
                i.max = std::stod(m.at("max"));
                inputs.push_back(i);
                if ((int)counts.size() <= i.cls) {
                    counts.resize((size_t)i.cls + 1, 0);
                }
                if (counts[(size_t)i.cls] < i.object + 1) {
                    counts[(size_t)i.cls] = i.object + 1;
                }
            } else if (tag == "robutt-output") {
                Output o;
                ss >> o.name;
                auto m = kv(ss);
                o.index = std::stoi(m.at("index"));
                o.circular = m.at("circular") == "1";
                o.min = std::stod(m.at("min"));
                o.max = std::stod(m.at("max"));
                o.height = m.at("defuzzifier") == "height";
                outputs.push_back(o);
            } else if (tag == "robutt-min-activation") {
                ss >> min_activation;
            }
        }
        eng.reset(fl::FllImporter().fromString(all.str()));
        std::string status;
        size_t n_rules = 0;
        for (size_t r = 0; r < eng->numberOfRuleBlocks(); r++) {
            n_rules += eng->getRuleBlock(r)->numberOfRules();
        }
        /* an export whose every rule folded to 0 for these object counts
         * (say, avoid_obstacles with no obstacle) is valid: nothing fires */
        if (n_rules > 0 && !eng->isReady(&status)) {
            throw std::runtime_error(path + ":0: error: fuzzylite says the engine is not ready: " + status);
        }
        for (auto &i : inputs) {
            i.var = eng->getInputVariable(i.name);
        }
        for (auto &o : outputs) {
            o.var = eng->getOutputVariable(o.name);
        }
    }

    void set_resolution(int r)
    {
        for (auto &o : outputs) {
            auto *d = dynamic_cast<fl::IntegralDefuzzifier *>(o.var->getDefuzzifier());
            if (d != nullptr) {
                d->setResolution(r);
            }
        }
    }

    /* The crisp value Robutt's rb_fuzzify_source reads, from Q4 fields. */
    static double feed(const Input &i, const rbx_obj_t &o)
    {
        if (i.source == "heading") {
            int32_t h = o.heading % (360 * 16);
            if (h < 0) {
                h += 360 * 16;
            }
            return h / 16.0;
        }
        int32_t x;
        if (i.source == "clearance") {
            x = o.distance - o.radius;
            x = x < 0 ? 0 : x;
        } else if (i.source == "distance") {
            x = o.distance;
        } else {
            x = o.radius;
        }
        double v = x / 16.0;
        return v < i.min ? i.min : (v > i.max ? i.max : v);
    }

    /* objs: class-major, as rbx_step gets them; objs of class c, k-th one. */
    void process(const std::vector<rbx_obj_t> &objs)
    {
        std::vector<std::vector<const rbx_obj_t *>> by(counts.size());
        for (const auto &o : objs) {
            if (o.cls < by.size()) {
                by[o.cls].push_back(&o);
            }
        }
        for (auto &i : inputs) {
            const auto &v = by[(size_t)i.cls];
            if ((size_t)i.object >= v.size()) {
                throw std::runtime_error("environment has fewer objects than the FLL was flattened for");
            }
            i.var->setValue(feed(i, *v[(size_t)i.object]));
        }
        eng->process();
    }

    static std::vector<Active> actives(const Output &o)
    {
        std::vector<Active> out;
        for (const fl::Activated &t : o.var->fuzzyOutput()->terms()) {
            Active a;
            a.term = t.getTerm()->getName();
            a.degree = t.getDegree();
            const fl::Term *term = t.getTerm();
            if (auto *tr = dynamic_cast<const fl::Triangle *>(term)) {
                a.a = tr->getVertexA();
                a.b = a.c = tr->getVertexB();
                a.d = tr->getVertexC();
            } else if (auto *tz = dynamic_cast<const fl::Trapezoid *>(term)) {
                a.a = tz->getVertexA();
                a.b = tz->getVertexB();
                a.c = tz->getVertexC();
                a.d = tz->getVertexD();
            } else if (auto *k = dynamic_cast<const fl::Constant *>(term)) {
                a.a = a.b = a.c = a.d = k->getValue();
            } else {
                a.a = a.b = a.c = a.d = NAN;
            }
            if (a.degree > 0.0) {
                out.push_back(a);
            }
        }
        return out;
    }
};

/* Centroid of a whole trapezoid (the set's own centre, Robutt's `centre`). */
static inline double set_centre(double a, double b, double c, double d)
{
    if (d == a) {
        return a;
    }
    double r = b - a, f = d - c, L = d - a;
    double area = L - (r + f) / 2.0;
    double mom = (d * d - a * a) / 2.0 - (d * f + a * r) / 2.0 + (f * f - r * r) / 6.0;
    return mom / area;
}

/*
 * A bound on fuzzylite's centroid sampling error: Centroid samples the
 * aggregated set g (here the sum of clipped trapezoids) at R cell midpoints
 * over [lo, hi], dx = (hi - lo) / R. With u = (x - C) g, the centroid error
 * is sum_cells (dx u(mid) - int u) / A', and
 *   a cell where g is linear:    |err| <= dx^3 |g'| / 12          (u quadratic)
 *   a cell holding a kink/jump:  |err| <= dx (W (S dx / 2 + J) + G dx / 2)
 * with S the sum of slopes, J the sum of jumps inside (lo, hi), G = sum h,
 * W = hi - lo, at most 4 kinks per clipped set; the sampled area A' is at
 * least A - (kink cells) dx (S dx / 2 + J), and A at least the largest
 * single clipped set's area.
 */
static inline double centroid_sampling_bound(const std::vector<Active> &act, double lo, double hi, int R)
{
    if (act.empty()) {
        return 0.0;
    }
    double W = hi - lo, dx = W / R;
    double S = 0, J = 0, G = 0, A = 0;
    for (const auto &s : act) {
        double h = s.degree > 1.0 ? 1.0 : s.degree;
        double r = s.b - s.a, f = s.d - s.c, L = s.d - s.a;
        if (r > 0) {
            S += 1.0 / r;
        } else if (s.a > lo) {
            J += h;
        }
        if (f > 0) {
            S += 1.0 / f;
        } else if (s.d < hi) {
            J += h;
        }
        G += h;
        double area = h * L - h * h * (r + f) / 2.0;
        A = area > A ? area : A;
    }
    double K = 4.0 * (double)act.size();
    double kink = dx * (W * (S * dx / 2 + J) + G * dx / 2);
    double num = K * kink + W * dx * dx * S / 12.0;
    double den = A - K * dx * (S * dx / 2 + J);
    if (den <= 0) {
        return INFINITY;
    }
    return num / den;
}

} /* namespace flside */

#endif /* FL_SIDE_HPP */
