// One process must never load two HDF5 libraries: deal.II links the openmpi
// flavour, so usp must too. Reads the process's own memory map.
#include <deal.II/base/hdf5.h>

#include <fstream>
#include <gtest/gtest.h>
#include <set>
#include <string>

#include "common/hdf5_file.h"

TEST(Hdf5Flavour, OneLibraryTheOpenmpiOne)
{
  // Use both: our writer and deal.II's HDF5 wrapper, so both are loaded.
  {
    usp::H5Writer w("flavour_test.h5");
    w.write("x", std::vector<double>{1.0}, "m", "test");
  }
  {
    dealii::HDF5::File f("flavour_test.h5", dealii::HDF5::File::FileAccessMode::open);
  }
  std::ifstream maps("/proc/self/maps");
  std::set<std::string> libraries;
  for (std::string line; std::getline(maps, line);)
    {
      const auto p = line.find('/');
      if (p == std::string::npos)
        continue;
      const std::string path = line.substr(p);
      const auto slash       = path.rfind('/');
      const std::string name = path.substr(slash + 1);
      if (name.rfind("libhdf5.so", 0) == 0 || name.rfind("libhdf5_openmpi.so", 0) == 0 ||
          name.rfind("libhdf5_serial.so", 0) == 0)
        libraries.insert(path);
    }
  ASSERT_EQ(libraries.size(), 1u) << "HDF5 libraries loaded: " << ::testing::PrintToString(libraries);
  EXPECT_NE(libraries.begin()->find("openmpi"), std::string::npos) << *libraries.begin();
}
