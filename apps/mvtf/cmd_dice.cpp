// `mvtf dice A B`: agreement of two label volumes (A the result, B the truth).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "load.hpp"
#include "mvtf/analysis/metrics.hpp"

namespace mvtf::cli {

namespace {
void add_dice(CLI::App& app) {
  auto* sub = app.add_subcommand("dice", "Dice and Jaccard of a label volume A against a truth B, per label");
  struct Args {
    std::string a, b;
    std::optional<std::string> a_label, b_label;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  sub->add_option("A", a->a, "result labels: .nrrd, .nii(.gz) or a dataset with labels")->required();
  sub->add_option("B", a->b, "truth labels, same grid")->required();
  sub->add_option("--a-label", a->a_label, "compare only these ids or names of A (comma-separated: their union) ...");
  sub->add_option("--b-label", a->b_label, "... against these of B (e.g. 8,9 for a tumour core)");
  sub->add_flag("--json", a->json, "print JSON");
  sub->callback([a] {
    if (a->a_label.has_value() != a->b_label.has_value())
      throw ArgumentError("give both --a-label and --b-label, or neither", {}, "--a-label");
    const LabelVolume la = load_labels(a->a), lb = load_labels(a->b);
    nlohmann::json j;
    auto row = [&](const std::string& name, const Confusion& c) {
      j[name] = {{"dice", c.dice()}, {"jaccard", c.jaccard()}, {"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}};
      if (!a->json)
        std::printf("%-12s dice %.4f  jaccard %.4f  (tp %lld fp %lld fn %lld)\n", name.c_str(), c.dice(),
                    c.jaccard(), static_cast<long long>(c.tp), static_cast<long long>(c.fp),
                    static_cast<long long>(c.fn));
    };
    if (a->a_label) {
      const std::vector<Label> ia = parse_label_ids(*a->a_label, la, "--a-label");
      const std::vector<Label> ib = parse_label_ids(*a->b_label, lb, "--b-label");
      row(*a->a_label + "~" + *a->b_label, compare_label_sets(la.voxels().view(), ia, lb.voxels().view(), ib));
    } else {
      const Agreement ag = compare_labels(la.voxels().view(), lb.voxels().view());
      for (const auto& l : ag.per_label) {
        const LabelInfo* info = lb.info(l.id);
        row(info && !info->name.empty() ? info->name : "label " + std::to_string(l.id), l.counts);
      }
      row("foreground", ag.foreground);
      j["mean_dice"] = ag.mean_dice;
      if (!a->json) std::printf("mean dice over truth labels %.4f\n", ag.mean_dice);
    }
    if (a->json) std::cout << j.dump(2) << "\n";
  });
}

const bool registered = register_command(50, add_dice);
}  // namespace

}  // namespace mvtf::cli
