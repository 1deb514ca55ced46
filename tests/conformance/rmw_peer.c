/* A ROS 2 system as rmw_cyclonedds puts it on the wire, on Cyclone DDS 0.10 (the series ROS 2
 * Humble and Jazzy ship): one participant with USER_DATA "enclave=/;", endpoints with USER_DATA
 * "typehash=RIHS01_...;", rmw's QoS (reliable, volatile, keep last; autodispose off), types
 * registered without type information (idlc -t), plain CDR. It plays
 *   - joint_state_broadcaster: /joint_states every 10 ms (keep last 1), an ideal plant: steer
 *     positions as last commanded, drive velocities as last commanded, drive positions NaN (a
 *     velocity-only drive joint, as the broadcaster publishes it);
 *   - two forward_command_controllers: /steer_position_controller/commands and
 *     /drive_velocity_controller/commands (Float64MultiArray, keep last 1);
 *   - teleop: /cmd_vel (Twist) every 50 ms, keep last 10;
 *   - Nav2 and a tf2 listener: /odom (keep last 10) and /tf (keep last 100);
 *   - rmw's graph cache: ros_discovery_info (transient local, keep all) and the DCPS built-in
 *     topics, to see the node as `ros2 node list` and `ros2 topic info -v` would.
 * It runs for SECONDS, then prints what it saw as one JSON object on stdout.
 *
 * usage: rmw_peer DOMAIN SECONDS HASH_TWIST HASH_JOINT_STATE HASH_FLOAT64_MULTI_ARRAY HASH_ODOMETRY
 *                 HASH_TF_MESSAGE HASH_PARTICIPANT_ENTITIES_INFO
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "ros2.h"

#define N_WHEELS 4
#define MAX_SAMPLES 64

static const char *JOINTS[2 * N_WHEELS] = {"fl_steer", "fr_steer", "rr_steer", "rl_steer",
                                           "fl_drive", "fr_drive", "rr_drive", "rl_drive"};

static void fail(const char *what, dds_return_t rc)
{
  fprintf(stderr, "rmw_peer: %s: %s\n", what, dds_strretcode(rc));
  exit(1);
}

static dds_entity_t check(const char *what, dds_entity_t e)
{
  if (e < 0)
    fail(what, e);
  return e;
}

/* rmw_cyclonedds's create_readwrite_qos for a profile (reliable, volatile unless asked). */
static dds_qos_t *rmw_qos(int32_t depth, int transient_local, const char *typehash)
{
  dds_qos_t *q = dds_create_qos();
  dds_qset_writer_data_lifecycle(q, false);
  if (depth > 0)
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  else
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  if (transient_local)
  {
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_durability_service(q, 0, depth > 0 ? DDS_HISTORY_KEEP_LAST : DDS_HISTORY_KEEP_ALL,
                                depth > 0 ? depth : DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  else
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  char ud[128];
  int n = snprintf(ud, sizeof(ud), "typehash=%s;", typehash);
  dds_qset_userdata(q, ud, (size_t)n);
  return q;
}

static dds_entity_t endpoint(dds_entity_t pp, const dds_topic_descriptor_t *desc, const char *name,
                             int writer, int32_t depth, int transient_local, const char *typehash)
{
  dds_entity_t topic = check(name, dds_create_topic(pp, desc, name, NULL, NULL));
  dds_qos_t *q = rmw_qos(depth, transient_local, typehash);
  dds_entity_t e = writer ? dds_create_writer(pp, topic, q, NULL) : dds_create_reader(pp, topic, q, NULL);
  dds_delete_qos(q);
  return check(name, e);
}

static void json_string(const char *s)
{
  putchar('"');
  for (; s && *s; s++)
  {
    if (*s == '"' || *s == '\\')
      putchar('\\');
    if ((unsigned char)*s >= 0x20)
      putchar(*s);
  }
  putchar('"');
}

static void json_doubles(const double *v, uint32_t n)
{
  putchar('[');
  for (uint32_t i = 0; i < n; i++)
    printf(i ? ", %.17g" : "%.17g", v[i]);
  putchar(']');
}

static char *userdata_of(const dds_qos_t *qos)
{
  void *ud = NULL;
  size_t size = 0;
  if (qos == NULL || !dds_qget_userdata(qos, &ud, &size) || ud == NULL)
    return strdup("");
  char *s = malloc(size + 1);
  memcpy(s, ud, size);
  s[size] = 0;
  dds_free(ud);
  return s;
}

int main(int argc, char **argv)
{
  if (argc != 9)
  {
    fprintf(stderr, "usage: rmw_peer DOMAIN SECONDS HASH_TWIST HASH_JOINT_STATE HASH_FLOAT64_MULTI_ARRAY "
                    "HASH_ODOMETRY HASH_TF_MESSAGE HASH_PARTICIPANT_ENTITIES_INFO\n");
    return 2;
  }
  dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  double seconds = atof(argv[2]);
  const char *h_twist = argv[3], *h_js = argv[4], *h_array = argv[5], *h_odom = argv[6], *h_tf = argv[7],
             *h_info = argv[8];

  dds_qos_t *pq = dds_create_qos();
  dds_qset_userdata(pq, "enclave=/;", strlen("enclave=/;"));
  dds_entity_t pp = check("participant", dds_create_participant(domain, pq, NULL));
  dds_delete_qos(pq);
  dds_guid_t own;
  dds_get_guid(pp, &own);

  dds_entity_t js_w = endpoint(pp, &sensor_msgs_msg_dds__JointState__desc, "rt/joint_states", 1, 1, 0, h_js);
  dds_entity_t steer_r = endpoint(pp, &std_msgs_msg_dds__Float64MultiArray__desc,
                                  "rt/steer_position_controller/commands", 0, 1, 0, h_array);
  dds_entity_t drive_r = endpoint(pp, &std_msgs_msg_dds__Float64MultiArray__desc,
                                  "rt/drive_velocity_controller/commands", 0, 1, 0, h_array);
  dds_entity_t cmd_w = endpoint(pp, &geometry_msgs_msg_dds__Twist__desc, "rt/cmd_vel", 1, 10, 0, h_twist);
  dds_entity_t odom_r = endpoint(pp, &nav_msgs_msg_dds__Odometry__desc, "rt/odom", 0, 10, 0, h_odom);
  dds_entity_t tf_r = endpoint(pp, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf", 0, 100, 0, h_tf);
  dds_entity_t info_r = endpoint(pp, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc,
                                 "ros_discovery_info", 0, 0, 1, h_info);
  dds_entity_t parts_r = check("DCPSParticipant", dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, NULL, NULL));
  dds_entity_t pubs_r = check("DCPSPublication", dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, NULL));
  dds_entity_t subs_r = check("DCPSSubscription", dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, NULL, NULL));

  double steer[N_WHEELS] = {0}, drive[N_WHEELS] = {0};
  long n_steer = 0, n_drive = 0, n_odom = 0, n_tf = 0, n_js = 0, n_cmd = 0, bad_steer = 0, bad_drive = 0;
  double odom_x = NAN, odom_y = NAN, tf_x = NAN;
  char odom_frame[64] = "", odom_child[64] = "", tf_frame[64] = "", tf_child[64] = "";
  char node_name[300] = "", node_ns[300] = "", node_enclave[128] = "";
  long node_readers = -1, node_writers = -1, gid_matches = 0;
  dds_guid_t node_guid;
  int node_known = 0;
  /* every other participant (its GUID, USER_DATA) and endpoint ("role topic|type|userdata"):
     the node is the participant whose GUID its ros_discovery_info entry names */
  dds_guid_t part_guid[32], ep_part[64];
  char part_ud[32][128], ep_text[64][256];
  int n_parts = 0, n_eps = 0;
  void *buf[MAX_SAMPLES];
  dds_sample_info_t info[MAX_SAMPLES];

  dds_time_t t0 = dds_time(), next_cmd = t0;
  for (long k = 0; dds_time() - t0 < (dds_time_t)(seconds * 1e9); k++)
  {
    dds_sleepfor(DDS_MSECS(10));
    /* the forward_command_controllers: the newest command */
    for (int which = 0; which < 2; which++)
    {
      memset(buf, 0, sizeof(buf));
      int n = dds_take(which ? drive_r : steer_r, buf, info, MAX_SAMPLES, MAX_SAMPLES);
      for (int i = 0; i < n; i++)
      {
        if (!info[i].valid_data)
          continue;
        const std_msgs_msg_dds__Float64MultiArray_ *m = buf[i];
        if (m->data._length != N_WHEELS)
        {
          (*(which ? &bad_drive : &bad_steer))++;
          continue;
        }
        memcpy(which ? drive : steer, m->data._buffer, sizeof(double) * N_WHEELS);
        (*(which ? &n_drive : &n_steer))++;
      }
      if (n > 0)
        dds_return_loan(which ? drive_r : steer_r, buf, n);
    }
    /* joint_state_broadcaster */
    sensor_msgs_msg_dds__JointState_ js;
    memset(&js, 0, sizeof(js));
    dds_time_t now = dds_time();
    js.header.stamp.sec = (int32_t)(now / DDS_NSECS_IN_SEC);
    js.header.stamp.nanosec = (uint32_t)(now % DDS_NSECS_IN_SEC);
    js.header.frame_id = "";
    double pos[2 * N_WHEELS], vel[2 * N_WHEELS];
    for (int i = 0; i < N_WHEELS; i++)
    {
      pos[i] = steer[i];
      vel[i] = 0.0;
      pos[N_WHEELS + i] = NAN; /* a velocity-only drive joint */
      vel[N_WHEELS + i] = drive[i];
    }
    js.name._length = js.name._maximum = 2 * N_WHEELS;
    js.name._buffer = (char **)JOINTS;
    js.position._length = js.position._maximum = 2 * N_WHEELS;
    js.position._buffer = pos;
    js.velocity._length = js.velocity._maximum = 2 * N_WHEELS;
    js.velocity._buffer = vel;
    if (dds_write(js_w, &js) == DDS_RETCODE_OK)
      n_js++;
    /* teleop */
    if (now >= next_cmd)
    {
      geometry_msgs_msg_dds__Twist_ tw = {{0.3, 0.0, 0.0}, {0.0, 0.0, 0.2}};
      if (dds_write(cmd_w, &tw) == DDS_RETCODE_OK)
        n_cmd++;
      next_cmd = now + DDS_MSECS(50);
    }
    /* Nav2: odom; a tf2 listener: /tf */
    memset(buf, 0, sizeof(buf));
    int n = dds_take(odom_r, buf, info, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; i++)
      if (info[i].valid_data)
      {
        const nav_msgs_msg_dds__Odometry_ *o = buf[i];
        n_odom++;
        odom_x = o->pose.pose.position.x;
        odom_y = o->pose.pose.position.y;
        snprintf(odom_frame, sizeof(odom_frame), "%s", o->header.frame_id);
        snprintf(odom_child, sizeof(odom_child), "%s", o->child_frame_id);
      }
    if (n > 0)
      dds_return_loan(odom_r, buf, n);
    memset(buf, 0, sizeof(buf));
    n = dds_take(tf_r, buf, info, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; i++)
      if (info[i].valid_data)
      {
        const tf2_msgs_msg_dds__TFMessage_ *m = buf[i];
        n_tf++;
        if (m->transforms._length > 0)
        {
          const geometry_msgs_msg_dds__TransformStamped_ *t = &m->transforms._buffer[0];
          tf_x = t->transform.translation.x;
          snprintf(tf_frame, sizeof(tf_frame), "%s", t->header.frame_id);
          snprintf(tf_child, sizeof(tf_child), "%s", t->child_frame_id);
        }
      }
    if (n > 0)
      dds_return_loan(tf_r, buf, n);
    /* the graph: participants (enclave), the node's entry, its endpoints */
    memset(buf, 0, sizeof(buf));
    n = dds_take(parts_r, buf, info, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; i++)
      if (info[i].valid_data)
      {
        const dds_builtintopic_participant_t *p = buf[i];
        if (memcmp(&p->key, &own, sizeof(own)) == 0)
          continue;
        char *ud = userdata_of(p->qos);
        if (n_parts < 32)
        {
          memcpy(&part_guid[n_parts], &p->key, sizeof(dds_guid_t));
          snprintf(part_ud[n_parts++], 128, "%s", ud);
        }
        free(ud);
      }
    if (n > 0)
      dds_return_loan(parts_r, buf, n);
    for (int which = 0; which < 2; which++)
    {
      dds_entity_t r = which ? subs_r : pubs_r;
      memset(buf, 0, sizeof(buf));
      n = dds_take(r, buf, info, MAX_SAMPLES, MAX_SAMPLES);
      for (int i = 0; i < n; i++)
        if (info[i].valid_data && n_eps < 64)
        {
          const dds_builtintopic_endpoint_t *e = buf[i];
          char *ud = userdata_of(e->qos);
          memcpy(&ep_part[n_eps], &e->participant_key, sizeof(dds_guid_t));
          snprintf(ep_text[n_eps++], 256, "%s %s|%s|%s", which ? "reader" : "writer", e->topic_name,
                   e->type_name, ud);
          free(ud);
        }
      if (n > 0)
        dds_return_loan(r, buf, n);
    }
    memset(buf, 0, sizeof(buf));
    n = dds_take(info_r, buf, info, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; i++)
      if (info[i].valid_data)
      {
        const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_ *m = buf[i];
        if (m->node_entities_info_seq._length == 0)
          continue;
        gid_matches++;
        memcpy(&node_guid, m->gid.data, sizeof(node_guid));
        node_known = 1;
        {
          const rmw_dds_common_msg_dds__NodeEntitiesInfo_ *e = &m->node_entities_info_seq._buffer[0];
          snprintf(node_name, sizeof(node_name), "%s", e->node_name);
          snprintf(node_ns, sizeof(node_ns), "%s", e->node_namespace);
          node_readers = (long)e->reader_gid_seq._length;
          node_writers = (long)e->writer_gid_seq._length;
        }
      }
    if (n > 0)
      dds_return_loan(info_r, buf, n);
  }
  for (int i = 0; i < n_parts && node_known; i++)
    if (memcmp(&part_guid[i], &node_guid, sizeof(node_guid)) == 0)
      snprintf(node_enclave, sizeof(node_enclave), "%s", part_ud[i]);
  printf("{\"joint_states_sent\": %ld, \"cmd_vel_sent\": %ld, \"steer_commands\": %ld, \"drive_commands\": %ld, "
         "\"bad_steer\": %ld, \"bad_drive\": %ld, \"last_steer\": ", n_js, n_cmd, n_steer, n_drive, bad_steer, bad_drive);
  json_doubles(steer, N_WHEELS);
  printf(", \"last_drive\": ");
  json_doubles(drive, N_WHEELS);
  printf(", \"odom\": %ld, \"odom_x\": %.17g, \"odom_y\": %.17g, \"odom_frame\": ", n_odom,
         isnan(odom_x) ? -1e300 : odom_x, isnan(odom_y) ? -1e300 : odom_y);
  json_string(odom_frame);
  printf(", \"odom_child\": ");
  json_string(odom_child);
  printf(", \"tf\": %ld, \"tf_x\": %.17g, \"tf_frame\": ", n_tf, isnan(tf_x) ? -1e300 : tf_x);
  json_string(tf_frame);
  printf(", \"tf_child\": ");
  json_string(tf_child);
  printf(", \"node_enclave\": ");
  json_string(node_enclave);
  printf(", \"node_name\": ");
  json_string(node_name);
  printf(", \"node_namespace\": ");
  json_string(node_ns);
  printf(", \"node_readers\": %ld, \"node_writers\": %ld, \"discovery_samples\": %ld, \"endpoints\": [",
         node_readers, node_writers, gid_matches);
  for (int i = 0, first = 1; i < n_eps && node_known; i++)
    if (memcmp(&ep_part[i], &node_guid, sizeof(node_guid)) == 0)
    {
      printf(first ? "" : ", ");
      first = 0;
      json_string(ep_text[i]);
    }
  printf("], \"participants\": %d, \"participants_with_enclave\": [", n_parts);
  for (int i = 0, first = 1; i < n_parts; i++)
    if (strncmp(part_ud[i], "enclave=", 8) == 0)
    {
      printf(first ? "" : ", ");
      first = 0;
      json_string(part_ud[i]);
    }
  printf("]}\n");
  dds_delete(pp);
  return 0;
}
