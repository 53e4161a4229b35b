# strategy_sim (issue 11): the ROS-free cooperative-strategy simulator coop_sim and the evaluation.
