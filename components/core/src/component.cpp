#include "berth/core/component.hpp"
#include "berth/core/log.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace berth {
namespace {
struct HelpPrinted {};
struct ConfigChecked {};
}  // namespace

void ComponentContext::finishParameters() {
  if (help_) {
    std::cout << cl_.usage() << "\n" << params_.help();
    throw HelpPrinted{};
  }
  params_.finalize();
  if (check_only_) {
    std::cout << cl_.program() << ": configuration ok\n";
    throw ConfigChecked{};
  }
}

std::string defaultParamsFile(const std::string& node_name) {
  const char* env = std::getenv("BERTH_CONFIG_DIR");
  const std::string dir = (env && *env) ? env : BERTH_CONFIG_DIR;
  return dir + "/" + node_name + ".yaml";
}

int runComponent(int argc, char** argv, const ComponentInfo& info,
                 const std::function<void(cli::CommandLine&)>& add_flags,
                 const std::function<int(ComponentContext&)>& body) {
  setProcessNodeName(info.node_name);
  cli::CommandLine cl(info.node_name, info.summary);
  const std::string default_file = defaultParamsFile(info.node_name);
  if (info.takes_params) {
    cl.addComponentFlags(default_file);
  } else {
    cl.addSwitch("--help", "print this help, then exit");
  }
  if (add_flags) add_flags(cl);
  try {
    cl.parse(argc, argv);
    params::Parameters p(info.node_name);
    int domain = 0;
    if (info.takes_params) {
      const auto files = cl.values("--params-file");  // in order: a later file overrides an earlier one
      if (files.empty() && std::filesystem::exists(default_file)) p.loadFile(default_file);
      for (const auto& f : files) p.loadFile(f);
      for (const auto& o : cl.values("--param")) p.setOverride(o);
      domain = cli::resolveDomainId(cl);
    }
    ComponentContext ctx(cl, p, domain, cl.has("--help"), info.takes_params && cl.has("--check-config"));
    if (!info.takes_params && cl.has("--help")) {
      std::cout << cl.usage();
      return 0;
    }
    return body(ctx);
  } catch (const HelpPrinted&) {
    return 0;
  } catch (const ConfigChecked&) {
    return 0;
  } catch (const cli::UsageError& e) {
    std::cerr << info.node_name << ": " << e.what() << "\n\n" << cl.usage();
    return 2;
  } catch (const params::ParameterError& e) {
    std::cerr << info.node_name << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << info.node_name << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace berth
