"""ParkFormer for LeRobot: policy, processors and the LeRobot env config of the parking world."""
