// Reading ball-in-socket folders and grouped constraint files: the shipped Panda recordings as
// they are, and the errors of files that cannot be used.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "kincal/input_error.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/io/constraint_files.hpp"
#include "kincal/io/socket_data.hpp"
#include "kincal/measure/constraint_metrics.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

std::string pandaFolder() { return testing::sourcePath("data/examples/panda_sockets/panda_1"); }

void write(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path) << text;
}

TEST(SocketData, ReadsThePandaRecordingsAsTheyAre) {
  const KinematicModel model = builtinModel("panda");
  SocketReadOptions o;
  o.socket_distance_mm = 50.0;
  const ConstraintSet set = readSocketFolder(pandaFolder(), model, o);
  validateConstraintSet(set, model);
  ASSERT_EQ(set.groups.size(), 6u);
  EXPECT_EQ(toolPositions(set), (std::vector<std::string>{"back-high", "front", "right"}));
  EXPECT_EQ(set.groups[2].name, "front/hole_0");
  EXPECT_EQ(set.groups[3].configurations.size(), 32u);  // front/hole_1.csv has 32 lines
  EXPECT_EQ(configurationCount(set), 182);
  ASSERT_EQ(set.distances.size(), 3u);
  EXPECT_EQ(set.distances[1].group_a, 2);
  EXPECT_EQ(set.distances[1].group_b, 3);
  EXPECT_DOUBLE_EQ(set.distances[1].distance_mm, 50.0);
  EXPECT_NE(set.groups[2].sources[4].find("front/hole_0.csv:5"), std::string::npos);
  // One tool position alone, and the split used to train on it and test on the others.
  const ConstraintSet front = readSocketFolder(pandaFolder() + "/front/", model, o);
  ASSERT_EQ(front.groups.size(), 2u);
  EXPECT_EQ(front.groups[0].position, "front");
  const ConstraintSet held_out = selectPositions(set, {"front"}, false);
  EXPECT_EQ(toolPositions(held_out), (std::vector<std::string>{"back-high", "right"}));
  EXPECT_EQ(held_out.distances.size(), 2u);
}


TEST(SocketData, SplitByToolPositionTrainsOnSomeAndTestsOnOthers) {
  const KinematicModel model = builtinModel("panda");
  SocketReadOptions o;
  o.socket_distance_mm = 50.0;
  const ConstraintSet set = readSocketFolder(pandaFolder(), model, o);
  const PositionSplit all = splitByPosition(set, {}, {});
  EXPECT_EQ(configurationCount(all.train), 182);
  EXPECT_TRUE(all.test.groups.empty());
  const PositionSplit rest = splitByPosition(set, {"front"}, {});
  EXPECT_EQ(toolPositions(rest.train), std::vector<std::string>{"front"});
  EXPECT_EQ(toolPositions(rest.test), (std::vector<std::string>{"back-high", "right"}));
  EXPECT_EQ(rest.train.distances.size(), 1u);
  const PositionSplit one = splitByPosition(set, {"front"}, {"right"});
  EXPECT_EQ(toolPositions(one.test), std::vector<std::string>{"right"});
  EXPECT_EQ(one.test.distances.size(), 1u);
  const auto message = [&](const std::vector<std::string>& train,
                           const std::vector<std::string>& test) {
    try {
      splitByPosition(set, train, test, "--train", "--test");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({"left"}, {}),
            "--train: no tool position 'left'; the data have back-high, front, right");
  EXPECT_EQ(message({"front"}, {"front"}),
            "--test: tool position 'front' is also trained on (--train)");
  EXPECT_EQ(message({}, {"right"}), "--test needs --train: without it every tool position is fitted");
}
TEST(SocketData, NominalModelPutsEachSocketInACloudOfMillimetres) {
  // The nominal Panda with the ball about 133.5 mm below the flange (hand 103.4 mm + ball
  // 30.1 mm): the consistency error of the raw recordings is a few mm, as the data's README says.
  KinematicModel model = builtinModel("panda");
  model.chain[findParameter(model, "tool.z")].nominal = 133.53;
  const ConstraintSet set = readSocketFolder(pandaFolder(), model, {});
  const ConsistencyReport r = constraintConsistency(model, set, Eigen::VectorXd());
  EXPECT_GT(r.mean_mm, 3.0);
  EXPECT_LT(r.mean_mm, 20.0);
}

TEST(SocketData, RefusesWhatCannotBeUsed) {
  const KinematicModel model = builtinModel("panda");
  const std::string dir = testing::makeTempDir("kincal-sockets");
  EXPECT_THROW(readSocketFolder(dir + "/missing", model, {}), InputError);
  EXPECT_THROW(readSocketFolder(dir, model, {}), InputError);  // no hole files
  write(dir + "/a/hole_0.csv", "1,2,3,4,5,6,7\n1,2,3,4,5,6\n");
  try {
    readSocketFolder(dir, model, {});
    ADD_FAILURE() << "a short line was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hole_0.csv:2: 6 values; expected 7"), std::string::npos)
        << e.what();
  }
  write(dir + "/a/hole_0.csv", "1,2,3,4,5,6,x\n");
  EXPECT_THROW(readSocketFolder(dir, model, {}), InputError);
  write(dir + "/a/hole_0.csv", "1,2,3,4,5,6,7\n");
  write(dir + "/a/hole_2.csv", "1,2,3,4,5,6,7\n");
  EXPECT_THROW(readSocketFolder(dir, model, {}), InputError);  // hole_1 missing
}

TEST(ConstraintFiles, ReadsGroupsAndDistances) {
  const KinematicModel model = builtinModel("panda");
  const std::string dir = testing::makeTempDir("kincal-groups");
  write(dir + "/g.csv",
        "group,kind,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg,j7_deg\n"
        "s0,point,0,10,0,-90,0,90,0\n"
        "s0,point,5,10,0,-90,0,90,0\n"
        "\n"
        "s1,point,0,20,0,-90,0,90,0\n"
        "s1,point,0,20,5,-90,0,90,0\n");
  write(dir + "/d.csv", "group_a,group_b,distance_mm\ns0,s1,50\n");
  ConstraintSet set = readGroupCsv(dir + "/g.csv", model);
  addDistancesCsv(dir + "/d.csv", &set);
  ASSERT_EQ(set.groups.size(), 2u);
  EXPECT_NEAR(set.groups[0].configurations[1][0], 5.0 * 3.14159265358979 / 180.0, 1e-12);
  EXPECT_EQ(set.groups[1].sources[0], dir + "/g.csv:5");
  ASSERT_EQ(set.distances.size(), 1u);
  EXPECT_DOUBLE_EQ(set.distances[0].sigma_mm, 0.1);
  validateConstraintSet(set, model);
  // Between plane groups: angles and distances become plane relations.
  write(dir + "/p.csv",
        "group,kind,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg,j7_deg\n"
        "top,plane,0,10,0,-90,0,90,0\ntop,plane,5,10,0,-90,0,90,0\ntop,plane,0,15,0,-90,0,90,0\n"
        "side,plane,0,20,0,-90,0,90,0\nside,plane,0,20,5,-90,0,90,0\nside,plane,0,25,0,-80,0,90,0\n");
  write(dir + "/a.csv", "group_a,group_b,angle_deg,sigma_deg\ntop,side,90,0.05\n");
  ConstraintSet planes = readGroupCsv(dir + "/p.csv", model);
  addDistancesCsv(dir + "/a.csv", &planes);
  ASSERT_EQ(planes.plane_relations.size(), 1u);
  EXPECT_NEAR(planes.plane_relations[0].value, 3.14159265358979 / 2, 1e-12);
  EXPECT_TRUE(planes.distances.empty());
  write(dir + "/a.csv", "group_a,group_b,angle_deg\ns0,s1,90\n");
  EXPECT_THROW(addDistancesCsv(dir + "/a.csv", &set), InputError);  // sockets, not planes
  write(dir + "/d.csv", "group_a,group_b,distance_mm\ns0,s2,50\n");
  EXPECT_THROW(addDistancesCsv(dir + "/d.csv", &set), InputError);
  write(dir + "/g.csv", "group,kind,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg,j7_deg\ns,cone,1,2,3,4,5,6,7\n");
  EXPECT_THROW(readGroupCsv(dir + "/g.csv", model), InputError);
}

}  // namespace
}  // namespace kincal
