<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Profiles bench_component can try (SNGNN2D_BENCH_QOS=<name>), loaded after the shipped
  qos/sngnn2d_qos.xml by the benchmark and by the node it starts. Benchmark-only: nothing ships
  them, and the shipped profiles are unchanged. docs/performance.md ("Delivery breakdown") has the
  figures each gave.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- best effort, keep last 1, no deadline (sngnn2d_realtime without its deadline timers) -->
    <data_writer profile_name="sngnn2d_bench_besteffort">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>64</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="sngnn2d_bench_besteffort">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>64</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- sngnn2d_reliable without positive acknowledgements (Fast DDS extension): the reader
         sends no ACKNACK for what arrived, the writer keeps each sample for 100 ms instead -->
    <data_writer profile_name="sngnn2d_bench_reliable_noack">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>640</max_samples>
          <max_instances>64</max_instances>
          <max_samples_per_instance>10</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <disablePositiveAcks>
          <enabled>true</enabled>
          <duration><sec>0</sec><nanosec>100000000</nanosec></duration>
        </disablePositiveAcks>
      </qos>
    </data_writer>
    <data_reader profile_name="sngnn2d_bench_reliable_noack">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>640</max_samples>
          <max_instances>64</max_instances>
          <max_samples_per_instance>10</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <disablePositiveAcks>
          <enabled>true</enabled>
        </disablePositiveAcks>
      </qos>
    </data_reader>
  </profiles>
</dds>
