<!-- The nodes of coop_mapping as nodelets (src/ros/nodelets.cpp): load them into one manager
     with launch/*.launch manager:=/coop_nodelets (two_masters.launch nodelets:=true). -->
<library path="lib/libcoop_nodelets">
  <class name="coop_mapping/OdeteSim" type="coop_mapping::nodelets::OdeteSim" base_class_type="nodelet::Nodelet">
    <description>Simulated Odete2 driver (odete_sim)</description>
  </class>
  <class name="coop_mapping/RosiSim" type="coop_mapping::nodelets::RosiSim" base_class_type="nodelet::Nodelet">
    <description>Simulated RoSi II rotating laser scanner (rosi_sim)</description>
  </class>
  <class name="coop_mapping/MasterExplorer" type="coop_mapping::nodelets::MasterExplorer" base_class_type="nodelet::Nodelet">
    <description>Frontier-based exploration of one master (master_explorer)</description>
  </class>
  <class name="coop_mapping/SlaveAgent" type="coop_mapping::nodelets::SlaveAgent" base_class_type="nodelet::Nodelet">
    <description>Task allocation, navigation and scanning of one slave (slave_agent)</description>
  </class>
  <class name="coop_mapping/RosiCapture" type="coop_mapping::nodelets::RosiCapture" base_class_type="nodelet::Nodelet">
    <description>RoSi scan capture: lines to 3D range images (rosi_capture)</description>
  </class>
  <class name="coop_mapping/RobotDescriptionPublisher" type="coop_mapping::nodelets::RobotDescriptionPublisher" base_class_type="nodelet::Nodelet">
    <description>URDF tree of one robot as static tf (robot_description_publisher)</description>
  </class>
  <class name="coop_mapping/Coordinator" type="coop_mapping::nodelets::Coordinator" base_class_type="nodelet::Nodelet">
    <description>The team's responder (coordinator)</description>
  </class>
  <class name="coop_mapping/MapFusion" type="coop_mapping::nodelets::MapFusion" base_class_type="nodelet::Nodelet">
    <description>Fusion of the slaves' scans into the 3D model (map_fusion)</description>
  </class>
  <class name="coop_mapping/EkfSlam" type="coop_mapping::nodelets::EkfSlam" base_class_type="nodelet::Nodelet">
    <description>EKF-SLAM / localization on landmarks (ekf_slam)</description>
  </class>
  <class name="coop_mapping/StereoFeatures" type="coop_mapping::nodelets::StereoFeatures" base_class_type="nodelet::Nodelet">
    <description>Natural landmarks from stereo pairs (stereo_features)</description>
  </class>
</library>
