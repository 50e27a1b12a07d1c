//! The node's wiring, in one place: parse the command line and parameters, load the model,
//! create the node (with rosout), its QoS, topics, publishers and subscriptions, then run one
//! loop until SIGINT or SIGTERM, so DDS can announce the exit.

use super::core::{NodeCore, Output};
use super::msgs::{DetectedObjectArray, MarkerArray, OccupancyGridMsg, Odometry, PACKAGE, PoseStamped, RegionSubgoal, StringMsg};
use super::params::{NodeParams, parse_ros_args, resolve_params, resolve_topic};
use super::security::{self, Security};
use crate::model::Model;
use futures::stream::{LocalBoxStream, StreamExt};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile, log::LogLevel, rosout};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Sensor streams (detections, pose): best effort and shallow. A best-effort subscription
/// matches both reliable and best-effort publishers, and a late sample is worth less than the
/// next one.
const SENSOR_QOS: QosProfile =
    QosProfile::subscription_default().reliability_best_effort().durability(Durability::Volatile).history(History::KeepLast { depth: 5 });

/// Commands (target): reliable, so a target is never lost; volatile, so it matches every publisher.
const COMMAND_QOS: QosProfile = QosProfile::subscription_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::Volatile)
    .history(History::KeepLast { depth: 10 });

/// The map: reliable and transient local with depth 1, as slam_toolbox and map_server publish
/// it, so the node gets the current map at once however late it starts.
const MAP_QOS: QosProfile = QosProfile::subscription_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::TransientLocal)
    .history(History::KeepLast { depth: 1 });

/// Outputs (goal_pose, ~/subgoal, ~/status, ~/regions): reliable and transient-local with depth 1, so a
/// late subscriber (Nav2 starting after us, RViz) gets the current goal at once; such a
/// publisher matches volatile subscriptions too.
const LATCHED_QOS: QosProfile = QosProfile::publisher_default()
    .reliability_reliable(WhenFull::DEFAULT)
    .durability(Durability::TransientLocal)
    .history(History::KeepLast { depth: 1 });

/// Runs the node with the process's arguments; the exit code says how it ended.
pub fn main(args: Vec<String>) -> ExitCode {
    match setup(&args) {
        Ok((core, names)) => {
            let runtime = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
                Ok(r) => r,
                Err(e) => return fail(1, &format!("cannot start the async runtime: {e}")),
            };
            let local = tokio::task::LocalSet::new();
            match local.block_on(&runtime, run(core, names)) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => fail(1, &e),
            }
        }
        Err((code, message)) => fail(code, &message),
    }
}

fn fail(code: u8, message: &str) -> ExitCode {
    eprintln!("srgnav_node: error: {message}");
    ExitCode::from(code)
}

/// Resolved node and topic names.
struct Names {
    namespace: String,
    node: String,
    detections: String,
    pose: String,
    target: String,
    goal: String,
    subgoal: String,
    status: String,
    regions: String,
    frontiers: String,
    map: String,
    security: Security,
}

fn setup(args: &[String]) -> Result<(NodeCore, Names), (u8, String)> {
    let ros = parse_ros_args(args).map_err(|e| (2, e.to_string()))?;
    let node = ros.node_name.clone().unwrap_or_else(|| "srgnav".into());
    let namespace = ros.namespace.clone().unwrap_or_else(|| "/".into());
    let full = format!("{}/{node}", namespace.trim_end_matches('/'));
    let params: NodeParams = resolve_params(&ros, &node, &full).map_err(|e| (2, e.to_string()))?;
    let security = security::resolve(|name| std::env::var(name).ok(), ros.enclave.as_deref()).map_err(|e| (2, e.to_string()))?;
    let model = Model::load(std::path::Path::new(&params.model_path)).map_err(|e| (1, e.to_string()))?;
    let topic = |name: &str| resolve_topic(name, &namespace, &node, &ros.remaps);
    let names = Names {
        detections: topic(&params.detections_topic),
        pose: topic(&params.pose_topic),
        target: topic(&params.target_topic),
        goal: topic(&params.goal_topic),
        subgoal: topic("~/subgoal"),
        status: topic("~/status"),
        regions: topic("~/regions"),
        frontiers: topic("~/frontiers"),
        map: topic(&params.map_topic),
        security,
        namespace,
        node,
    };
    let core = NodeCore::new(params, model).map_err(|e| (2, e.to_string()))?;
    Ok((core, names))
}

/// The context options with the enclave's security (SROS2 keys are not encrypted, so the key
/// file's password is empty), or an error when this build has no DDS security to give.
fn secured(options: ContextOptions, security: &Security) -> Result<ContextOptions, String> {
    match security {
        #[cfg(feature = "sros2")]
        Security::Enclave(dir) => Ok(options.enable_security(dir, String::new())),
        #[cfg(not(feature = "sros2"))]
        Security::Enclave(dir) => Err(format!(
            "ROS_SECURITY_ENABLE is true (enclave {}), but this srgnav_node was built without DDS security: build it with `--features sros2`",
            dir.display()
        )),
        Security::Off | Security::Unsecured(_) => Ok(options),
    }
}

fn dds<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> String + '_ {
    move |e| format!("{what}: {e:?}")
}

async fn run(mut core: NodeCore, names: Names) -> Result<(), String> {
    // ROS_DOMAIN_ID as every ROS 2 node reads it (ros2-client's default is domain 0)
    let domain = match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if !v.trim().is_empty() => v.trim().parse::<u16>().map_err(|_| format!("ROS_DOMAIN_ID `{v}` is not a domain number"))?,
        _ => 0,
    };
    let options = secured(ContextOptions::new().domain_id(domain), &names.security)?;
    let context = Context::with_options(options).map_err(dds("creating the DDS context (with its security, if on)"))?;
    let node_name = NodeName::new(&names.namespace, &names.node).map_err(dds("node name"))?;
    let mut node = context.new_node(node_name, NodeOptions::new().enable_rosout(true)).map_err(dds("creating the node"))?;
    let spinner = node.spinner().map_err(dds("node spinner"))?;
    tokio::task::spawn_local(async move {
        let _ = spinner.spin().await;
    });

    let topic = |node: &mut Node, name: &str, package: &str, ty: &str, qos: &QosProfile| {
        let parsed = Name::parse(name).map_err(dds(name))?;
        node.create_topic(&parsed, MessageTypeName::new(package, ty), qos).map_err(dds(name))
    };
    let detections_topic = topic(&mut node, &names.detections, PACKAGE, "DetectedObjectArray", &SENSOR_QOS)?;
    let target_topic = topic(&mut node, &names.target, "std_msgs", "String", &COMMAND_QOS)?;
    let goal_topic = topic(&mut node, &names.goal, "geometry_msgs", "PoseStamped", &LATCHED_QOS)?;
    let subgoal_topic = topic(&mut node, &names.subgoal, PACKAGE, "RegionSubgoal", &LATCHED_QOS)?;
    let status_topic = topic(&mut node, &names.status, "std_msgs", "String", &LATCHED_QOS)?;
    let regions_topic = topic(&mut node, &names.regions, "visualization_msgs", "MarkerArray", &LATCHED_QOS)?;
    let frontiers_topic = topic(&mut node, &names.frontiers, "visualization_msgs", "MarkerArray", &LATCHED_QOS)?;
    let map_topic = topic(&mut node, &names.map, "nav_msgs", "OccupancyGrid", &MAP_QOS)?;

    let detections_sub = node.create_subscription::<DetectedObjectArray>(&detections_topic, Some(SENSOR_QOS)).map_err(dds("detections"))?;
    let target_sub = node.create_subscription::<StringMsg>(&target_topic, Some(COMMAND_QOS)).map_err(dds("target"))?;
    let goal_pub = node.create_publisher::<PoseStamped>(&goal_topic, Some(LATCHED_QOS)).map_err(dds("goal_pose"))?;
    let subgoal_pub = node.create_publisher::<RegionSubgoal>(&subgoal_topic, Some(LATCHED_QOS)).map_err(dds("subgoal"))?;
    let status_pub = node.create_publisher::<StringMsg>(&status_topic, Some(LATCHED_QOS)).map_err(dds("status"))?;
    let regions_pub = node.create_publisher::<MarkerArray>(&regions_topic, Some(LATCHED_QOS)).map_err(dds("regions"))?;
    let frontiers_pub = node.create_publisher::<MarkerArray>(&frontiers_topic, Some(LATCHED_QOS)).map_err(dds("frontiers"))?;
    // without a map the node neither subscribes to one nor waits for it
    let map_sub = if core.params().use_map {
        Some(node.create_subscription::<OccupancyGridMsg>(&map_topic, Some(MAP_QOS)).map_err(dds("map"))?)
    } else {
        None
    };

    let odometry = core.params().pose_type == "odometry";
    let (pose_stamped_sub, odometry_sub);
    let mut poses: LocalBoxStream<_> = if odometry {
        let t = topic(&mut node, &names.pose, "nav_msgs", "Odometry", &SENSOR_QOS)?;
        odometry_sub = node.create_subscription::<Odometry>(&t, Some(SENSOR_QOS)).map_err(dds("pose"))?;
        odometry_sub.async_stream().map(|r| r.map(|(m, _)| (m.header.stamp, m.pose.pose))).boxed_local()
    } else {
        let t = topic(&mut node, &names.pose, "geometry_msgs", "PoseStamped", &SENSOR_QOS)?;
        pose_stamped_sub = node.create_subscription::<PoseStamped>(&t, Some(SENSOR_QOS)).map_err(dds("pose"))?;
        pose_stamped_sub.async_stream().map(|r| r.map(|(m, _)| (m.header.stamp, m.pose))).boxed_local()
    };
    let mut detections = detections_sub.async_stream().boxed_local();
    let mut targets = target_sub.async_stream().boxed_local();
    let mut maps: LocalBoxStream<_> = match &map_sub {
        Some(sub) => sub.async_stream().boxed_local(),
        None => futures::stream::pending().boxed_local(),
    };

    let log = |level: LogLevel, text: &str| {
        eprintln!("[srgnav] {}: {text}", if level == LogLevel::Warn { "warn" } else { "info" });
        rosout!(node, level, "{}", text);
    };
    log(
        LogLevel::Info,
        &format!(
            "ready: detections {}, pose {}, target {}, map {} -> {}, {}, {}",
            names.detections,
            names.pose,
            names.target,
            if core.params().use_map { names.map.as_str() } else { "(none: use_map is false)" },
            names.goal,
            names.subgoal,
            names.status
        ),
    );
    match &names.security {
        Security::Enclave(dir) => log(LogLevel::Info, &format!("DDS security on, enclave {}", dir.display())),
        Security::Unsecured(why) => log(LogLevel::Warn, &format!("running WITHOUT DDS security: {why}")),
        Security::Off => {}
    }
    // the state before any target, latched: `~/status` always has something to say
    if let Err(e) = status_pub.publish(StringMsg { data: "idle".into() }) {
        eprintln!("[srgnav] warn: publishing failed: {e:?}");
    }
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    let mut terminate =
        tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).map_err(|e| format!("SIGTERM handler: {e}"))?;
    loop {
        let outputs = tokio::select! {
            Some(result) = detections.next() => match result {
                Ok((msg, info)) => core.on_detections_from(info.publisher_gid().to_bytes16(), &msg, Instant::now()),
                Err(e) => vec![Output::Warn(format!("a detection message could not be read: {e:?}"))],
            },
            Some(result) = poses.next() => match result {
                Ok((stamp, pose)) => core.on_pose(stamp, &pose, Instant::now()),
                Err(e) => vec![Output::Warn(format!("a pose message could not be read: {e:?}"))],
            },
            Some(result) = maps.next() => match result {
                Ok((msg, _)) => core.on_map(msg, Instant::now()),
                Err(e) => vec![Output::Warn(format!("a map message could not be read: {e:?}"))],
            },
            Some(result) = targets.next() => match result {
                Ok((msg, _)) => core.on_target(&msg.data, Instant::now()),
                Err(e) => vec![Output::Warn(format!("a target message could not be read: {e:?}"))],
            },
            _ = tick.tick() => core.on_tick(Instant::now()),
            _ = tokio::signal::ctrl_c() => break,
            _ = terminate.recv() => break,
        };
        for output in outputs {
            let sent = match output {
                Output::Goal(goal) => goal_pub.publish(goal).map_err(|e| format!("{e:?}")),
                Output::Subgoal(subgoal) => subgoal_pub.publish(subgoal).map_err(|e| format!("{e:?}")),
                Output::Status(text) => status_pub.publish(StringMsg { data: text }).map_err(|e| format!("{e:?}")),
                Output::Regions(markers) => regions_pub.publish(markers).map_err(|e| format!("{e:?}")),
                Output::Frontiers(markers) => frontiers_pub.publish(markers).map_err(|e| format!("{e:?}")),
                Output::Warn(text) => {
                    let _: () = log(LogLevel::Warn, &text);
                    Ok(())
                }
                Output::Info(text) => {
                    let _: () = log(LogLevel::Info, &text);
                    Ok(())
                }
            };
            if let Err(e) = sent {
                eprintln!("[srgnav] warn: publishing failed: {e}");
            }
        }
    }
    log(LogLevel::Info, "shutting down");
    Ok(())
}
