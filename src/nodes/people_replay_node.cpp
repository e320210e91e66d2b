// Replays recorded keypoints as People messages. See include/diffusion_facilitator/ros/people_replay.h.
#include "ros/node_main.h"
#include "ros/people_replay.h"

int main(int argc, char** argv) {
  return diffusion_facilitator::runNode<diffusion_facilitator::PeopleReplay>(argc, argv, "people_replay");
}
