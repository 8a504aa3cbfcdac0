#include "amr/runtime/topics.hpp"

#include "amr/dds/type_support.hpp"

namespace amr::topics {

namespace {
template <class T>
CatalogueEntry entry(const Topic<T>& t) {
  return CatalogueEntry{t.name, dds::TypeSupport<T>::kRosName, t.qos};
}
}  // namespace

const std::vector<CatalogueEntry>& catalogue() {
#define AMR_CATALOGUE_ENTRY(var, type, topic_name, profile_call) entry(var),
  static const std::vector<CatalogueEntry> all = {AMR_TOPIC_CATALOGUE(AMR_CATALOGUE_ENTRY)};
#undef AMR_CATALOGUE_ENTRY
  return all;
}

const CatalogueEntry* findInCatalogue(std::string_view ros_name) {
  for (const auto& e : catalogue()) {
    if (ros_name.size() < e.name.size() + 1 || !ros_name.ends_with(e.name)) continue;
    if (ros_name[ros_name.size() - e.name.size() - 1] == '/') return &e;
  }
  return nullptr;
}

}  // namespace amr::topics
